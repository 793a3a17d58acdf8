// The interpreter loop (docs/semantics.md, "One instruction"), one case per instruction of
// src/lang/instructions.def, as a template on the goal test: run() (interpreter.cpp) instantiates
// it with the domain's virtual goal test, and a domain may instantiate it with its own goal test
// inline (passing run_loop<G> to the Domain constructor), which saves a call per step and leaves
// every register to the loop. Include this file only in interpreter.cpp and in a domain's .cpp that
// does so.
//
// Every case follows the same order: check legality (reading only), pre-charge the cost, then
// write. So an instruction that halts or is interrupted leaves the tape untouched except for the
// advanced ip, and the prefix ends there (Try restores the ip with everything else). The checks of
// a primitive's pops and pushes and its constant cost come from its row of instructions.def (CASE,
// STACK_CHECK, COST); the rest of its checks and its writes are its case's.
#pragma once

#include <algorithm>
#include <cassert>
#include <iterator>
#include <limits>
#include <string_view>

#include "machine/domain.hpp"
#include "machine/exec.hpp"
#include "machine/interpreter.hpp"

namespace oops {

// What a goal test says: whether the task is solved, and what the test cost (docs/semantics.md,
// "Goal tests").
struct GoalTest {
  bool solved;
  Time cost;
};

// A Goal for run_loop is a class built from the task's tape at the start of each run, with
//   static constexpr bool present;             // false: there is no goal test at all
//   static constexpr bool reads_registers;     // whether the test reads dp or the ip (the loop
//                                              // keeps them in locals; true: flushed first)
//   GoalTest operator()(const Tape& tp) const;   // the test, on the tape after an instruction
// and, for a goal that may be a function's (GoalTiming::AT_END, domain.hpp),
//   bool at_end;                               // tested only where the program ends
// A Goal without at_end is tested after every instruction, decided when the loop is compiled.
// A goal may also declare
//   static constexpr Time domain_cells_cost;   // its test reads the domain's cells and nothing
//                                              // else, and always costs this much
// Its cost is charged with the instruction before it (one compare for both). Only domain
// instructions write those cells (no case of the loop does), so in run()'s loop such a test is
// evaluated after the first instruction and after each domain instruction only: it could not hold
// after the others unless it held, and ended the run, before. (Try's ring loop, a few
// instructions an entry, evaluates it after every instruction.)
// A goal may name the domain's hot instructions, compiled into the loop (a direct call the
// compiler inlines, where the others go through the handler's pointer):
//   using inlined_instructions = InlinedInstructions<handler, ...>;
// Each call builds its own Exec (make(t)): one that only an inlined handler sees never has its
// address taken, so the compiler keeps its fields in registers; the handler called through its
// pointer gets one of its own, on a copy of the time, so that the loop's time never has its
// address taken either.
template <DomainHandler... H>
struct InlinedInstructions {
  template <class MakeExec>
  [[gnu::always_inline]] static Flow call(DomainHandler h, const MakeExec& make, Time& t,
                                          const char*& reason) {
    Flow f = Flow::CONTINUE;
    if (((h == H && (f = run<H>(make, t, reason), true)) || ...)) return f;
    return run_through_pointer(h, make, t, reason);
  }
  template <DomainHandler G, class MakeExec>
  [[gnu::always_inline]] static Flow run(const MakeExec& make, Time& t, const char*& reason) {
    Exec x = make(t);
    const Flow f = G(x);
    reason = x.reason;
    return f;
  }
  template <class MakeExec>
  static Flow run_through_pointer(DomainHandler h, const MakeExec& make, Time& t,
                                  const char*& reason) {
    Time own = t;
    Exec x = make(own);
    const Flow f = h(x);
    t = own;
    reason = x.reason;
    return f;
  }
};
template <class Goal, class MakeExec>
[[gnu::always_inline]] inline Flow call_domain_instruction(DomainHandler h, const MakeExec& make,
                                                           Time& t, const char*& reason) {
  if constexpr (requires { typename Goal::inlined_instructions; })
    return Goal::inlined_instructions::call(h, make, t, reason);
  return InlinedInstructions<>::call(h, make, t, reason);
}
template <class Goal>
constexpr bool may_test_at_end() {
  return requires(const Goal& g) { g.at_end; };
}
template <class Goal>
constexpr bool reads_domain_cells_only() {
  return requires { Goal::domain_cells_cost; };
}

namespace loop_detail {

constexpr Value VMAX = std::numeric_limits<Value>::max();
constexpr Value VMIN = std::numeric_limits<Value>::min();

inline bool add_ok(Value a, Value b, Value* r) { return !__builtin_add_overflow(a, b, r); }
inline bool sub_ok(Value a, Value b, Value* r) { return !__builtin_sub_overflow(a, b, r); }
inline bool mul_ok(Value a, Value b, Value* r) { return !__builtin_mul_overflow(a, b, r); }

// x^y for y >= 0 by squaring; false on overflow.
inline bool pow_ok(Value x, Value y, Value* r) {
  Value result = 1, b = x;
  while (y > 0) {
    if (y & 1)
      if (!mul_ok(result, b, &result)) return false;
    y >>= 1;
    if (y > 0 && !mul_ok(b, b, &b)) return false;
  }
  *r = result;
  return true;
}

// gcd(|x|, |y|), gcd(0, 0) = 0; false when it is 2^63 (x and y in {0, MIN}, not both 0).
inline bool gcd_ok(Value x, Value y, Value* r) {
  uint64_t a = x < 0 ? 0 - static_cast<uint64_t>(x) : static_cast<uint64_t>(x);
  uint64_t b = y < 0 ? 0 - static_cast<uint64_t>(y) : static_cast<uint64_t>(y);
  while (b != 0) {
    const uint64_t t = a % b;
    a = b;
    b = t;
  }
  if (a > static_cast<uint64_t>(VMAX)) return false;
  *r = static_cast<Value>(a);
  return true;
}

// The multiplications binomial(n, k) takes: min(k, n - k) for 0 <= k <= n, min(k, -n - 1) for
// n < 0 (through C(n, k) = (-1)^k C(k - n - 1, k)), 0 where the result is 0 or 1 by definition.
inline Value binomial_steps(Value n, Value k) {
  if (k <= 0) return 0;
  if (n >= 0) return k > n ? 0 : std::min(k, n - k);
  return std::min(k, -(n + 1));
}

// C(n, k) for any n: 0 for k < 0 or 0 <= n < k; false on overflow. Each step's product is
// divisible by i + 1 (it is i + 1 times C(m, i + 1)), done in 128 bits so no step overflows early.
inline bool binomial_ok(Value n, Value k, Value* r) {
  if (k < 0 || (n >= 0 && k > n)) {
    *r = 0;
    return true;
  }
  bool negative = false;
  __int128 m = n;
  if (n < 0) {  // C(n, k) = (-1)^k C(k - n - 1, k)
    m = static_cast<__int128>(k) - n - 1;
    negative = (k & 1) != 0;
  }
  const __int128 steps = std::min<__int128>(k, m - k);
  const __int128 limit = negative ? -static_cast<__int128>(VMIN) : VMAX;  // C(m, i) grows with i
  __int128 c = 1;
  for (__int128 i = 0; i < steps; ++i) {
    c = c * (m - i) / (i + 1);
    if (c > limit) return false;
  }
  *r = static_cast<Value>(negative ? -c : c);
  return true;
}

// base + x for a base-relative ds index: saturates instead of overflowing, so an index far outside
// the data stack stays outside it.
inline Value rel(Value base, Value x) {
  Value r;
  return !__builtin_add_overflow(base, x, &r) ? r : (x > 0 ? VMAX : VMIN);
}

inline Value floor_div(Value x, Value y) {
  Value q = x / y;
  if ((x % y != 0) && ((x < 0) != (y < 0))) --q;
  return q;
}

// The stack checks that instructions.def gives op (none for the loop's own ops: NONE, DECLARED,
// DOMAIN, QUOTED, COUNT): the values it needs on ds, the room it needs above them, and whether its
// case starts with them (check FIRST).
struct StackChecks {
  int need = 0, room = 0;
  bool first = true;
  constexpr bool operator==(const StackChecks&) const = default;
};
constexpr StackChecks stack_checks(Op op) {
  if (!is_primitive(op)) return {};
  const PrimitiveInfo& p = primitive(op);
  return {p.pops, p.pushes > p.pops ? p.pushes - p.pops : 0, p.check == StackCheck::FIRST};
}

// The cost that instructions.def gives op where it is a number, or its constant part.
template <Op op>
constexpr Time fixed_cost() {
  constexpr Time c = leading_cost(primitive(op).cost);
  static_assert(c >= 0, "instructions.def gives this instruction no constant cost");
  return c;
}

// Whether two instructions that share a case have the same row apart from their names.
constexpr bool same_contract(Op a, Op b) {
  return stack_checks(a) == stack_checks(b) &&
         std::string_view(primitive(a).cost) == primitive(b).cost;
}

}  // namespace loop_detail

// The loop itself (Runner's contract, interpreter.hpp): a ring of tapes taken round-robin, a
// ring of one being run()'s single tape. In a ring of n > 1 tapes each tape's turn is one
// instruction, as Try interleaves them: the single-tape loop with max_steps = 1, so that both share
// every case. kTraced: whether it reports every step to `trace`; kRing: a ring of n > 1 (the ring
// instance hands a ring of one, such as a root run of many instructions, to run()'s loop).
// Without, trace is unused and n is 1: the instances are separate so that the untraced loop never
// tests for a trace and run()'s loop keeps its registers for one tape.
template <class Goal, bool kTraced, bool kRing>
RunResult run_loop_body(LoopCall& call) {
  using namespace loop_detail;
  static_assert(!(kTraced && kRing), "a ring is not traced");
  if constexpr (kRing) {
    if (call.n == 1)  // tapes[ring[0]] alone: run()'s loop, the same steps and charges
      return run_loop_body<Goal, false, false>(call);
  }
  // What the call gives (LoopCall): read once here, where a ring's turn would read it again.
  const Model& m = *call.m;
  UndoLog& log = *call.log;
  const Addr qp = call.qp;
  const Time limit = call.limit;
  [[maybe_unused]] TraceSink* const trace = kTraced ? call.trace : nullptr;
  // What the loop reads often lives in locals. Tape cells are int64 like t, steps and the limits,
  // so anything reached through a reference or a member would have to be reloaded after every
  // cell write (the compiler cannot rule out aliasing); locals stay in registers. What only a few
  // cases need is read there, so that a tape's turn starts cheaply: a ring of n > 1 tapes
  // switches tapes after every instruction.
  const Language& lang = m.lang;
  const Token* const code = m.code.data();
  const Op* const ops = lang.ops();
  const DomainHandler* const domain_handlers = lang.domain_handlers();
  const uint64_t max_token = static_cast<uint64_t>(lang.max_token());

  // The loop's label, macros and case lists are laid out by hand (clang-format would run the
  // token-pasting case lists together).
  // clang-format off
  // The readings of the semantics: those that only a few cases need are read there (a call to the
  // loop, a ring's few instructions, should not pay for them).
  const Semantics& sem = lang.semantics();
#define FREE_GOAL_TESTS (sem.free_goal_tests)
  // A goal test of constant cost (reads_domain_cells_only) is charged together with the
  // instruction before it: one compare in CHARGE covers both. An instruction that fits but whose
  // test does not runs, and the run ends after it (held_stop below).
  constexpr bool kFoldedGoal = Goal::present && reads_domain_cells_only<Goal>();
  constexpr Time reserve = [] {
    if constexpr (kFoldedGoal) return Goal::domain_cells_cost;
    return Time{0};
  }();
  // (run() and ring_runner() give this loop only tapes whose goal tests are charged: Runners)
  assert(!kFoldedGoal || !FREE_GOAL_TESTS);
  // The time left instead of t (one compare per charge), less the reserve for the next goal
  // test, shared by the ring's tapes, and the instructions of earlier turns; both are written
  // back to t and steps on every exit.
  Time left = limit - call.t - reserve;
  [[maybe_unused]] uint64_t executed = 0;
  const int64_t turn_steps = kRing ? 1 : call.max_steps;
  size_t at = call.pos;  // the ring position whose turn it is (a local: pos may alias a cell)
  RunResult res{Stop::STEPS};
  // jmp1 and pip targets: any code address, or only the program under test's (docs/fidelity.md)
#define LOWEST_TARGET (sem.jumps_own_program ? m.running_start : Addr{1})
  // oldq_end = "returns": a frame that oldq called returns past its program's frozen end
  const bool returns_at_end = sem.oldq_returns_at_end;
#define RET_TOKEN (lang.token_of(Op::RET))
  // code on ds that runs past its top returns (semantics.ds_code_returns), if there is a ret
#define DS_CODE_RETURNS (sem.ds_code_returns && RET_TOKEN != 0)
  // lang.valid(v): 1 <= v <= max_token (one unsigned compare) and not a gap (ops[0] is NONE)
  auto valid = [&](Value v) { return static_cast<uint64_t>(v) <= max_token && ops[v] != Op::NONE; };
  // A stop decided during an instruction that takes effect once it is done (kFoldedGoal): the
  // loop ends after it (steps_left = 0), the steps it still had held in held_steps. The run
  // ends there, so they are set once a call, not each turn.
  [[maybe_unused]] Stop held_stop = Stop::STEPS;
  [[maybe_unused]] int64_t held_steps = 0;

[[maybe_unused]] turn:  // a tape's turn (a ring of one has one); the tape's state is read afresh
  Tape& tp = *call.tapes[call.ring[at]];
  // header cells c[Tape::DP] ..., then ds: ds[k] is c[Tape::DS0 + k] (one pointer for both)
  Cell* const c = tp.cells();
  // frame k is cs[3k .. 3k+2]: ip, base, out (read where a turn starts; a call or a return
  // moves the current frame's pointer by one frame)
  Cell* const cs = tp.cs_cells();
  // its next fetch is the request, found before the turn (a ring of one finds it by fetching)
  // (a tape whose goal is tested at the end is tested before its request: its fetch finds it)
  if (kRing && cs[3 * c[Tape::CP].v].v == qp + 1 &&
      !(may_test_at_end<Goal>() && tp.domain && tp.domain->goal_timing() == GoalTiming::AT_END)) {
    call.t = limit - (left + reserve);
    call.steps += executed;
    call.pos = at;
    return {Stop::REQUEST, nullptr};
  }
  // the capacities: a ring's turn, one instruction, reads them where it needs them
  [[maybe_unused]] const int64_t ds_cap_ = kRing ? 0 : tp.limits().ds;
  [[maybe_unused]] const int64_t cs_cap_ = kRing ? 0 : tp.limits().cs;
#define DS_CAP (kRing ? tp.limits().ds : ds_cap_)
#define CS_CAP (kRing ? tp.limits().cs : cs_cap_)
#define FNS0 (tp.fns0())  // function k: code, in, out at c[FNS0 + 3k ..] (few cases: read there)
  const Goal goal(tp);
  // the test after an instruction: a ring's turn builds its goal there, where it is used once
#define STEP_GOAL_TEST() (kRing ? Goal(tp)(tp) : goal(tp))
  const bool at_end = [&] {
    if constexpr (may_test_at_end<Goal>()) return goal.at_end;
    return false;
  }();
  // The highest address the current frame may fetch from: qp, or under semantics.oldq_end =
  // "returns" the frozen end of the program an oldq frame runs (its third cell holds -2 - end),
  // past which the frame returns as if a ret stood there. Set wherever cp changes.
  Addr fetch_end = qp;
  int64_t steps_left = turn_steps;

  // Mirrors of the tape cells that every step reads: dp, cp, the current frame fr (cells ip,
  // base, out), its ip, and the quote flag. dp and the ip are written to their cells only when
  // something else may read them (FLUSH_DP, FLUSH_IP below); every other write goes to the tape
  // through the log at once (SETCP) and updates the mirror with it. dp is reloaded after a domain
  // instruction (SYNC_DATA), which may change it through Exec.
  // (cp and the quote flag are read from their cells where needed: few cases do, and a local
  // held across the loop costs a register every step)
  Value dp;
  Cell* fr;  // cs + 3 cp
  Addr ip;
  // The decode table: ops, or quoted_ops in quote mode, where every token but qot decodes to
  // QUOTED. So quote mode costs nothing per step outside it.
  const Op* dec;

#define V(i) (c[i].v)
#define SET(i, x) log.set(c[i], (x))
#define SETC(cell, x) log.set(*(cell), (x))
#define EXIT(stop)         \
  do {                     \
    res = {stop, nullptr}; \
    goto done;             \
  } while (0)
#define HALT(why)              \
  do {                         \
    res = {Stop::HALT, (why)}; \
    goto done;                 \
  } while (0)
// An instruction counts as executed when it completes or halts by illegal use; one cut off by the
// pre-charge rule before it charged anything does not (its step is given back).
#define CHARGE(cost)                                                   \
  do {                                                                 \
    const Time cost_ = (cost);                                         \
    if (cost_ > left) [[unlikely]] {                                   \
      if (cost_ > left + reserve) {                                    \
        ++steps_left;                                                  \
        EXIT(Stop::INTERRUPT);                                         \
      }                                                                \
      /* it fits, the goal test after it does not */                  \
      held_steps += steps_left;                                        \
      steps_left = 0;                                                  \
      held_stop = Stop::INTERRUPT;                                     \
    }                                                                  \
    left -= cost_ + reserve; /* and the goal test's after it */        \
  } while (0)
// A halt after CHARGE: the goal test that CHARGE paid for does not run.
#define HALT_CHARGED(why) \
  do {                    \
    left += reserve;      \
    HALT(why);            \
  } while (0)
#define NEED(k) \
  if (dp < (k)) HALT("data stack underflow")
#define ROOM(k) \
  if (dp + (k) > DS_CAP) HALT("data stack overflow")
// The checks of ID's pops and pushes (instructions.def): CASE starts its case with them where the
// row says FIRST; a LATER case puts STACK_CHECK where they belong.
#define STACK_CHECKS_(ID)                            \
  do {                                               \
    constexpr StackChecks s_ = stack_checks(Op::ID); \
    if constexpr (s_.need > 0) NEED(s_.need);        \
    if constexpr (s_.room > 0) ROOM(s_.room);        \
  } while (0)
#define STACK_CHECK(ID)                                                                \
  do {                                                                                 \
    static_assert(!stack_checks(Op::ID).first, #ID ": instructions.def checks FIRST"); \
    STACK_CHECKS_(ID);                                                                 \
  } while (0)
#define COST(ID) (fixed_cost<Op::ID>())  // the constant cost in ID's row
#define DS(k) (c[Tape::DS0 + (k)].v)
#define SETDS(k, x) log.set(c[Tape::DS0 + (k)], (x))
// dp and the ip live in their locals between instructions: they are written to their cells
// (FLUSH_DP, FLUSH_IP) only where something else may read them: before a call or return switches
// frames (the ip), before a domain instruction, a trace or a goal test that reads_registers sees
// the tape, and on every exit. One or two logged cell writes per instruction saved; the tape after
// run() is the same.
#define SETDP(x) dp = (x)
#define FLUSH_DP()                          \
  do {                                      \
    if (V(Tape::DP) != dp) SET(Tape::DP, dp); \
  } while (0)
#define SETIP(x) ip = (x)
#define FLUSH_IP() SETC(fr, ip)
#define FLUSH_REGISTERS() \
  do {                    \
    FLUSH_DP();           \
    FLUSH_IP();           \
  } while (0)
// a call writes the new frame's cells before cp; a return pops to the caller's frame
#define SET_FETCH_END()                                                                  \
  do {                                                                               \
    if (returns_at_end) fetch_end = fr[2].v <= -2 ? std::min<Value>(qp, -2 - fr[2].v) : qp; \
  } while (0)
// cp becomes cp + d, d = 1 (a call) or -1 (a return)
#define MOVE_FRAME(cp, d)    \
  do {                       \
    FLUSH_IP();              \
    SET(Tape::CP, (cp) + d); \
    fr += 3 * d;             \
    ip = fr->v;              \
    SET_FETCH_END();         \
  } while (0)
#define SYNC()                                 \
  do {                                         \
    dp = V(Tape::DP);                          \
    fr = cs + 3 * V(Tape::CP);                 \
    ip = fr->v;                                \
    dec = V(Tape::QUOTE) != 0 ? lang.quoted_ops() : ops; \
    SET_FETCH_END();                               \
  } while (0)
// after a domain instruction: it changes data (ds, dp, Ds, its own cells), never the control
// state (cp, the frames, the quote flag; DomainHandler, lang/language.hpp), so only dp is reloaded
#define SYNC_DATA()                                                        \
  do {                                                                     \
    dp = V(Tape::DP);                                                      \
    assert(fr == cs + 3 * V(Tape::CP) && fr->v == ip);                 \
  } while (0)
#define BASE_ (fr[1].v)  // the current frame's base

// Dispatch (as in Lua's lvm.c): a switch, or, where the compiler has labels as values (GCC,
// Clang), a jump to the address of the case's label, taken from a table that expands from the
// same list as Op: no range check. OOPS_SWITCH_DISPATCH=ON (CMake) selects the switch.
#if defined(__GNUC__) && !defined(OOPS_SWITCH_DISPATCH)
  static const void* const jump_table[] = {
      &&L_NONE,
#define X(id, name, group, pops, pushes, check, cost) &&L_##id,
#include "lang/instructions.def"
#undef X
      &&L_DECLARED, &&L_DOMAIN, &&L_QUOTED, &&L_COUNT};
  static_assert(std::size(jump_table) == static_cast<size_t>(Op::COUNT) + 1);
#define DISPATCH(o) goto* jump_table[static_cast<int>(o)];
#define LABEL(ID) L_##ID:
#else
#define DISPATCH(o) switch (o)
#define LABEL(ID) case Op::ID:
#endif
// The case of instruction ID, or of two with the same contract, starting with the stack checks
// that their row says come first.
#define CASE(ID) \
  LABEL(ID)      \
  if constexpr (stack_checks(Op::ID).first) STACK_CHECKS_(ID);
#define CASE2(A, B)                                                            \
  LABEL(A)                                                                     \
  LABEL(B)                                                                     \
  do {                                                                         \
    static_assert(same_contract(Op::A, Op::B), #A ", " #B ": different rows"); \
  } while (0);                                                                 \
  if constexpr (stack_checks(Op::A).first) STACK_CHECKS_(A);
// An instruction whose stack effect says all but its value: the shape of its case, held to its row
// of instructions.def.
#define SHAPE(ID, pops_, pushes_)                                                           \
  static_assert(primitive(Op::ID).pops == (pops_) && primitive(Op::ID).pushes == (pushes_), \
                #ID ": instructions.def gives another stack effect")
#define NEXT goto step_done  // the instruction is done: on to the goal test
// Which of a case's instructions runs, decoded again from the token (a case reached in quote mode
// is reached through exec, which decodes with ops too), so that the fetch need not keep the op.
#define OP_OF_Z (ops[z])
// Where the program ends (it asks for the token after its last, or its main program returns): a
// goal tested at the end is tested here, charged as after an instruction; SOLVED if it holds,
// else `otherwise`.
#define END(otherwise)                                               \
  do {                                                               \
    if (at_end) {                                                    \
      if constexpr (Goal::reads_registers) FLUSH_REGISTERS();        \
      const GoalTest g_ = goal(tp);                                  \
      const Time cost_ = FREE_GOAL_TESTS ? 0 : g_.cost;              \
      if (cost_ > left) EXIT(Stop::INTERRUPT);                       \
      left -= cost_;                                                 \
      if (g_.solved) EXIT(Stop::SOLVED);                             \
    }                                                                \
    otherwise;                                                       \
  } while (0)

  SYNC();
  if constexpr (kFoldedGoal && !kRing) {
    // run()'s loop tests such a goal after the first instruction and after each domain
    // instruction: only those write the domain's cells. If it holds now, it holds after the
    // first instruction unless that is a domain instruction (whose case tests it anew).
    if (steps_left > 0 && goal(tp).solved) {
      held_steps = steps_left - 1;
      steps_left = 1;
      held_stop = Stop::SOLVED;
    }
  }
  while (steps_left > 0) {
    Value z;  // the token (a Value: one from ds is used as it was loaded, not narrowed)
    Op op;  // dec[z]
    Addr next;
    // fetch
    if (ip > 0) {
      if (ip > fetch_end) [[unlikely]] {
        if (ip > qp) {
          if (ip == qp + 1) END(EXIT(Stop::REQUEST));
          HALT("ip beyond the code");
        }
        // a program oldq called ran past its frozen end: it returns (semantics.oldq_end)
        z = RET_TOKEN;
        op = z ? dec[z] : Op::RET;
        next = ip;
      } else {
        z = code[ip];
        op = dec[z];
        next = ip + 1;
      }
    } else {
      const int64_t k = -ip;
      // one unsigned compare for 1 <= k <= dp
      if (static_cast<uint64_t>(k - 1) >= static_cast<uint64_t>(dp)) [[unlikely]] {
        // code on ds that runs past the top: as if a ret token stood there
        if (k != dp + 1 || !DS_CODE_RETURNS) HALT("ip outside the data stack");
        z = RET_TOKEN;
        op = dec[z];
        next = ip;
      } else {
        const uint64_t v = static_cast<uint64_t>(DS(k));
        // lang.valid(v): 1 <= v <= max_token (one unsigned compare), not a gap (dec[0] is NONE;
        // CASE(NONE) halts for a gap on ds, untraced: a trace reports no step for it)
        if (v > max_token) [[unlikely]]
          HALT("executed a value that is no instruction");
        z = static_cast<Value>(v);
        op = dec[v];
        if constexpr (kTraced) {
          if (op == Op::NONE) [[unlikely]] HALT("executed a value that is no instruction");
        }
        next = ip - 1;  // code on ds runs from lower to higher ds index
      }
    }
    if constexpr (kTraced) {
      FLUSH_REGISTERS();
      trace->step(m, tp, ip, static_cast<Token>(z));
    }
    SETIP(next);
    --steps_left;

  dispatch:
    DISPATCH(op) {
      CASE(NONE)
        if (ip <= 0) {  // a gap on ds: not executed, not quoted; it halts as its fetch would
          ++steps_left;
          SETIP(ip + 1);  // the ip stays on it (code on ds runs downwards)
          HALT("executed a value that is no instruction");
        }
        if (V(Tape::QUOTE) != 0 && z != lang.token_of(Op::QOT)) goto quoted;  // a gap in q is quoted too
        HALT("executed a value that is no instruction");
      CASE(QUOTED)
      quoted:
        // quote mode: the token is pushed as a number instead of being executed (no row of
        // instructions.def: its check and cost are the loop's)
        ROOM(1);
        CHARGE(1);
        SETDS(dp + 1, z);
        SETDP(dp + 1);
        NEXT;

// ( -- val )
#define PUSH(ID, val)   \
  CASE(ID) {            \
    SHAPE(ID, 0, 1);    \
    CHARGE(COST(ID));   \
    SETDS(dp + 1, val); \
    SETDP(dp + 1);      \
    NEXT;               \
  }
      PUSH(C0, 0) PUSH(C1, 1) PUSH(C2, 2) PUSH(C3, 3) PUSH(C4, 4) PUSH(C5, 5)
      PUSH(C6, 6) PUSH(C7, 7) PUSH(C8, 8) PUSH(C9, 9)
      PUSH(M1, -1) PUSH(M2, -2) PUSH(M3, -3) PUSH(M4, -4) PUSH(M5, -5) PUSH(M6, -6)
      PUSH(M7, -7) PUSH(M8, -8) PUSH(M9, -9)

// ( x -- r ): expr sets r, false on overflow
#define UNARY(ID, expr)                       \
  CASE(ID) {                                  \
    SHAPE(ID, 1, 1);                          \
    const Value x = DS(dp);                   \
    Value r;                                  \
    if (!(expr)) HALT("arithmetic overflow"); \
    CHARGE(COST(ID));                         \
    SETDS(dp, r);                             \
    NEXT;                                     \
  }
      UNARY(INC, add_ok(x, 1, &r))
      UNARY(DEC, sub_ok(x, 1, &r))
      UNARY(BY2, mul_ok(x, 2, &r))
      UNARY(NEG, sub_ok(0, x, &r))

// ( x y -- r ): expr sets r, false on overflow
#define BINARY(ID, expr)                      \
  CASE(ID) {                                  \
    SHAPE(ID, 2, 1);                          \
    const Value x = DS(dp - 1), y = DS(dp);   \
    Value r;                                  \
    if (!(expr)) HALT("arithmetic overflow"); \
    CHARGE(COST(ID));                         \
    SETDS(dp - 1, r);                         \
    SETDP(dp - 1);                            \
    NEXT;                                     \
  }
      BINARY(ADD, add_ok(x, y, &r))
      BINARY(MUL, mul_ok(x, y, &r))
      BINARY(EQ, (r = x == y, true))
      BINARY(AND, (r = x > 0 && y > 0, true))
      BINARY(MIN, (r = std::min(x, y), true))
      BINARY(MAX, (r = std::max(x, y), true))
      BINARY(GCD, gcd_ok(x, y, &r))
      BINARY(OR, (r = x > 0 || y > 0, true))
#undef BINARY
// x op y where the operands' order matters: y is the top unless the semantics put x there
#define ORDERED_BINARY(ID, expr)                                                \
  CASE(ID) {                                                                    \
    SHAPE(ID, 2, 1);                                                            \
    const bool swap_ = lang.semantics().first_operand_on_top;                   \
    const Value x = DS(swap_ ? dp : dp - 1), y = DS(swap_ ? dp - 1 : dp);       \
    Value r;                                                                    \
    if (!(expr)) HALT("arithmetic overflow");                                   \
    CHARGE(COST(ID));                                                           \
    SETDS(dp - 1, r);                                                           \
    SETDP(dp - 1);                                                              \
    NEXT;                                                                       \
  }
      ORDERED_BINARY(SUB, sub_ok(x, y, &r))
      ORDERED_BINARY(GEQ, (r = x >= y, true))
      ORDERED_BINARY(GRT, (r = x > y, true))
#undef ORDERED_BINARY

      CASE(DIV) {
        const bool swap_ = lang.semantics().first_operand_on_top;
        const Value x = DS(swap_ ? dp : dp - 1), y = DS(swap_ ? dp - 1 : dp);
        if (y == 0) HALT("division by zero");
        if (x == VMIN && y == -1) HALT("arithmetic overflow");
        CHARGE(COST(DIV));
        SETDS(dp - 1, floor_div(x, y));
        SETDP(dp - 1);
        NEXT;
      }
      CASE(MOD) {
        const bool swap_ = lang.semantics().first_operand_on_top;
        const Value x = DS(swap_ ? dp : dp - 1), y = DS(swap_ ? dp - 1 : dp);
        if (y == 0) HALT("division by zero");
        CHARGE(COST(MOD));
        // the remainder of div's floor division, with the sign of y; MIN mod -1 is 0 (the
        // quotient would overflow, the remainder does not)
        const Value r = y == -1 ? 0 : x % y;
        SETDS(dp - 1, r != 0 && ((r < 0) != (y < 0)) ? r + y : r);
        SETDP(dp - 1);
        NEXT;
      }
      CASE(POWR) {
        const bool swap_ = lang.semantics().first_operand_on_top;
        const Value x = DS(swap_ ? dp : dp - 1), y = DS(swap_ ? dp - 1 : dp);
        if (y < 0) HALT("powr with a negative exponent");
        CHARGE(y > 1 ? y : 1);
        Value r;
        if (!pow_ok(x, y, &r)) HALT_CHARGED("arithmetic overflow");
        SETDS(dp - 1, r);
        SETDP(dp - 1);
        NEXT;
      }
      CASE(BIN) {
        const bool swap_ = lang.semantics().first_operand_on_top;
        const Value x = DS(swap_ ? dp : dp - 1), y = DS(swap_ ? dp - 1 : dp);
        const Value multiplications = binomial_steps(x, y);
        CHARGE(multiplications > 1 ? multiplications : 1);
        Value r;
        if (!binomial_ok(x, y, &r)) HALT_CHARGED("arithmetic overflow");
        SETDS(dp - 1, r);
        SETDP(dp - 1);
        NEXT;
      }
      UNARY(NOT, (r = x <= 0, true))
#undef UNARY

// ( x1 x2 y1 y2 -- r1 r2 ): expr1 sets r1, expr2 r2, false on overflow
#define VEC2(ID, expr1, expr2)                                                  \
  CASE(ID) {                                                                    \
    SHAPE(ID, 4, 2);                                                            \
    const Value x1 = DS(dp - 3), x2 = DS(dp - 2), y1 = DS(dp - 1), y2 = DS(dp); \
    Value r1, r2;                                                               \
    if (!(expr1) || !(expr2)) HALT("arithmetic overflow");                      \
    CHARGE(COST(ID));                                                           \
    SETDS(dp - 3, r1);                                                          \
    SETDS(dp - 2, r2);                                                          \
    SETDP(dp - 2);                                                              \
    NEXT;                                                                       \
  }
      VEC2(MUL2, mul_ok(x1, x2, &r1), mul_ok(y1, y2, &r2))
      VEC2(ADD2, add_ok(x1, x2, &r1), add_ok(y1, y2, &r2))
      VEC2(SUB2, sub_ok(x1, x2, &r1), sub_ok(y1, y2, &r2))
#undef VEC2
      CASE(NEG2) {
        const Value x1 = DS(dp - 1), x2 = DS(dp);
        if (x1 == VMIN || x2 == VMIN) HALT("arithmetic overflow");
        CHARGE(COST(NEG2));
        SETDS(dp - 1, -x1);
        SETDS(dp, -x2);
        NEXT;
      }
      CASE(PUSHONE2)
        CHARGE(COST(PUSHONE2));
        SETDS(dp + 1, 1);
        SETDS(dp + 2, 1);
        SETDP(dp + 2);
        NEXT;

      // pushing code
      CASE(GETQ) {
        Program p;
        if (!m.frozen_program(DS(dp), qp, &p)) HALT("getq: no such program");
        const Value len = p.end - p.start + 1 > 0 ? p.end - p.start + 1 : 0;
        const Value d = dp - 1;
        if (len > DS_CAP - d) HALT("data stack overflow");
        CHARGE(len > 1 ? len : 1);
        for (Value k = 0; k < len; ++k) SETDS(d + 1 + k, code[p.start + k]);
        SETDP(d + len);
        NEXT;
      }
      CASE(INSQ) {
        const Value base = BASE_;
        Program p;
        if (!m.frozen_program(DS(dp - 1), qp, &p)) HALT("insq: no such program");
        const Value d = dp - 2, above = rel(base, DS(dp));
        if (above < 0 || above > d) HALT("insq: position outside the data stack");
        const Value len = p.end - p.start + 1 > 0 ? p.end - p.start + 1 : 0;
        if (len > DS_CAP - d) HALT("data stack overflow");
        const Value cost = len + (d - above);
        CHARGE(cost > 1 ? cost : 1);
        for (Value k = d; k > above; --k) SETDS(k + len, DS(k));
        for (Value k = 0; k < len; ++k) SETDS(above + 1 + k, code[p.start + k]);
        SETDP(d + len);
        NEXT;
      }

      // editing strings
      CASE(CPN) {
        const Value cnt = DS(dp), d = dp - 1;
        if (cnt < 0 || cnt > d) HALT("cpn: count outside the data stack");
        if (cnt > DS_CAP - d) HALT("data stack overflow");
        CHARGE(cnt > 1 ? cnt : 1);
        // cells d+1 .. d+cnt from d-cnt+1 .. d, by pointer (one induction variable)
        for (Cell *to = &c[Tape::DS0 + d + 1], *const end = to + cnt; to != end; ++to)
          SETC(to, to[-cnt].v);
        SETDP(d + cnt);
        NEXT;
      }
      CASE(CPNB) {
        const Value base = BASE_;
        const Value cnt = DS(dp), d = dp - 1;
        if (cnt < 0 || rel(base, cnt) > d) HALT("cpnb: count outside the data stack");
        if (cnt > DS_CAP - d) HALT("data stack overflow");
        CHARGE(cnt > 1 ? cnt : 1);
        for (Value k = 1; k <= cnt; ++k) SETDS(d + k, DS(base + k));
        SETDP(d + cnt);
        NEXT;
      }
      CASE(UP)
        CHARGE(COST(UP));
        SETDS(dp + 1, DS(dp));
        SETDP(dp + 1);
        NEXT;
      CASE(FIND) {
        const Value x = DS(dp), d = dp - 1;
        Value k = d;
        while (k >= 1 && DS(k) != x) --k;
        const Value inspected = k >= 1 ? d - k + 1 : d;
        CHARGE(inspected > 1 ? inspected : 1);
        SETDS(dp, k >= 1 ? d - k + 1 : 0);
        NEXT;
      }
      CASE(MVN) {
        const Value base = BASE_;
        const Value a = rel(base, DS(dp - 2)), b = rel(base, DS(dp - 1)), cnt = DS(dp), d = dp - 3;
        if (cnt < 0) HALT("mvn: negative count");
        if (cnt > 0 && (a < 1 || a > d - cnt + 1 || b < 1 || b > d - cnt + 1))
          HALT("mvn: range outside the data stack");
        CHARGE(cnt > 1 ? cnt : 1);
        if (b < a)
          for (Value k = 0; k < cnt; ++k) SETDS(b + k, DS(a + k));
        else
          for (Value k = cnt - 1; k >= 0; --k) SETDS(b + k, DS(a + k));
        SETDP(d);
        NEXT;
      }
      CASE(DELN) {
        const Value base = BASE_;
        const Value s = rel(base, DS(dp - 1)), cnt = DS(dp), d = dp - 2;
        if (cnt < 0) HALT("deln: negative count");
        if (cnt > 0 && (s < 1 || s > d - cnt + 1)) HALT("deln: range outside the data stack");
        const Value moved = cnt > 0 ? d - (s + cnt - 1) : 0;
        CHARGE(moved > 1 ? moved : 1);
        for (Value k = 0; k < moved; ++k) SETDS(s + k, DS(s + cnt + k));
        SETDP(d - cnt);
        NEXT;
      }

      // simple stack manipulators
      CASE(DEL)
        CHARGE(COST(DEL));
        SETDP(dp - 1);
        NEXT;
      CASE(CLEAR)
        CHARGE(COST(CLEAR));
        SETDP(0);
        NEXT;
      PUSH(DP2DS, dp + 1)
      CASE(SETDP) {
        const Value x = DS(dp);
        if (x < 0 || x > DS_CAP) HALT("setdp: outside the data stack");
        CHARGE(COST(SETDP));
        SETDP(x);
        NEXT;
      }
      PUSH(IP2DS, ip)  // ip has been advanced: the next instruction
      PUSH(BASE, BASE_)
      CASE(FROMD) {
        const Value Dp = V(Tape::DDP);
        if (Dp < 1) HALT("Ds is empty");
        STACK_CHECK(FROMD);
        CHARGE(COST(FROMD));
        SETDS(dp + 1, V(tp.Ds0() + Dp));
        SETDP(dp + 1);
        NEXT;
      }
      CASE(TOD) {
        const Value Dp = V(Tape::DDP);
        if (Dp >= tp.limits().Ds) HALT("Ds overflow");
        CHARGE(COST(TOD));
        SET(tp.Ds0() + Dp + 1, DS(dp));
        SET(Tape::DDP, Dp + 1);
        SETDP(dp - 1);
        NEXT;
      }
      CASE(DELD) {
        const Value Dp = V(Tape::DDP);
        if (Dp < 1) HALT("Ds is empty");
        CHARGE(COST(DELD));
        SET(Tape::DDP, Dp - 1);
        NEXT;
      }
      PUSH(TOPF, V(Tape::FNP))
      CASE2(INTOPF, OUTOPF) {
        const Value fnp = V(Tape::FNP);
        if (fnp < 1) HALT("no self-made function");
        STACK_CHECK(INTOPF);
        CHARGE(COST(INTOPF));
        const int64_t field = OP_OF_Z == Op::INTOPF ? 1 : 2;  // in or out of function fnp
        SETDS(dp + 1, V(FNS0 + 3 * fnp + field));
        SETDP(dp + 1);
        NEXT;
      }
      CASE(POPF) {
        const Value fnp = V(Tape::FNP);
        if (fnp < 1) HALT("no self-made function");
        STACK_CHECK(POPF);
        CHARGE(COST(POPF));
        SETDS(dp + 1, fnp);
        SETDP(dp + 1);
        SET(Tape::FNP, fnp - 1);
        NEXT;
      }
      CASE(XMN) {
        const Value a = DS(dp - 1), b = DS(dp), d = dp - 2;
        if (a < 1 || a > d || b < 1 || b > d) HALT("xmn: index outside the data stack");
        CHARGE(COST(XMN));
        const Value va = DS(d - a + 1), vb = DS(d - b + 1);
        SETDS(d - a + 1, vb);
        SETDS(d - b + 1, va);
        SETDP(d);
        NEXT;
      }
      CASE(EX) {
        CHARGE(COST(EX));
        const Value x = DS(dp - 1), y = DS(dp);
        SETDS(dp - 1, y);
        SETDS(dp, x);
        NEXT;
      }
      CASE(XMNB) {
        const Value base = BASE_;
        const Value a = rel(base, DS(dp - 1)), b = rel(base, DS(dp)), d = dp - 2;
        if (a < 1 || a > d || b < 1 || b > d) HALT("xmnb: index outside the data stack");
        CHARGE(COST(XMNB));
        const Value va = DS(a), vb = DS(b);
        SETDS(a, vb);
        SETDS(b, va);
        SETDP(d);
        NEXT;
      }
      CASE(OUTN) {
        const Value k = DS(dp), d = dp - 1;
        if (k < 1 || k > d) HALT("outn: index outside the data stack");
        CHARGE(COST(OUTN));
        SETDS(dp, DS(d - k + 1));
        NEXT;
      }
      CASE(OUTB) {
        const Value base = BASE_;
        const Value i = rel(base, DS(dp)), d = dp - 1;
        if (i < 1 || i > d) HALT("outb: index outside the data stack");
        CHARGE(COST(OUTB));
        SETDS(dp, DS(i));
        NEXT;
      }
      CASE(INN) {
        const Value k = DS(dp), d = dp - 1;
        if (k < 1 || k > d) HALT("inn: index outside the data stack");
        CHARGE(COST(INN));
        SETDS(d - k + 1, DS(d));
        SETDP(d);
        NEXT;
      }
      CASE(INNB) {
        const Value base = BASE_;
        const Value i = rel(base, DS(dp)), d = dp - 1;
        if (i < 1 || i > d) HALT("innb: index outside the data stack");
        CHARGE(COST(INNB));
        SETDS(i, DS(d));
        SETDP(d);
        NEXT;
      }
#undef PUSH

      // control
      CASE(JMP1) {
        const Value a = DS(dp - 1), cond = DS(dp);
        if (cond > 0 && (a < LOWEST_TARGET || a > qp + 1)) HALT("jmp1: target outside the code");
        CHARGE(COST(JMP1));
        if (cond > 0) SETIP(a);
        SETDP(dp - 2);
        NEXT;
      }
      CASE(PIP) {
        const Value a = DS(dp);
        if (a < LOWEST_TARGET || a > qp + 1) HALT("pip: target outside the code");
        CHARGE(COST(PIP));
        SETIP(a);
        SETDP(dp - 1);
        NEXT;
      }
      // one case for both rows: ret has no stack check, rt0 puts its own below
      LABEL(RET)
      LABEL(RT0) {
        static_assert(stack_checks(Op::RET).need == 0 && stack_checks(Op::RET).room == 0);
        static_assert(COST(RET) == COST(RT0));  // a returning rt0 is charged as ret
        const Value base = BASE_;
        Value d = dp;
        if (OP_OF_Z == Op::RT0) {
          STACK_CHECK(RT0);
          d = dp - 1;
          if (lang.semantics().rt0_nonpositive ? DS(dp) > 0 : DS(dp) != 0) {
            CHARGE(COST(RT0));
            SETDP(d);
            NEXT;
          }
        }
        const Value cp = V(Tape::CP);
        if (cp < 1) {
          if (!at_end) HALT("ret in the main program");
          // a function returns its answer: the end of its run
          CHARGE(COST(RET));
          if (d != dp) SETDP(d);
          END(HALT("the main program returned without the expected answer"));
        }
        const Value out = fr[2].v;
        if (out >= 0 && d - base < out) HALT("ret: fewer results than the call promised");
        CHARGE(COST(RET));
        if (out >= 0) {
          for (Value k = 1; k <= out; ++k) SETDS(base + k, DS(d - out + k));
          d = base + out;
        }
        if (d != dp) SETDP(d);
        MOVE_FRAME(cp, -1);
        NEXT;
      }
      CASE(EXEC) {
        const Value x = DS(dp);
        if (!valid(x)) HALT("exec: no such instruction");
        CHARGE(COST(EXEC));  // its own unit; the executed instruction charges its cost
        left += reserve;     // and the goal test after it
        SETDP(dp - 1);
        z = x;
        op = ops[z];  // exec is never quoted, so the quote table does not apply
        goto dispatch;
      }
      CASE2(BSF, BSJMP) {
        const Value base = BASE_;
        const Value k = DS(dp), d = dp - 1;
        const Value cell = rel(rel(base, k), 1);
        if (k < 0 || cell < 1 || cell > d) HALT("bsf: no code above that entry");
        const Value cp = V(Tape::CP);
        const bool pushes_frame = OP_OF_Z == Op::BSF;
        if (pushes_frame && cp >= CS_CAP) HALT("call stack overflow");
        CHARGE(COST(BSF));
        SETDP(d);
        if (pushes_frame) {
          Cell* const nf = fr + 3;
          SETC(nf, -cell);
          SETC(nf + 1, base);
          SETC(nf + 2, -1);
          MOVE_FRAME(cp, 1);
        } else {
          SETIP(-cell);
        }
        NEXT;
      }
      CASE(QOT)
        CHARGE(COST(QOT));
        SET(Tape::QUOTE, V(Tape::QUOTE) != 0 ? 0 : 1);
        dec = V(Tape::QUOTE) != 0 ? lang.quoted_ops() : ops;
        NEXT;
      CASE(DEF) {
        const Value fnp = V(Tape::FNP);
        if (fnp >= tp.limits().fns) HALT("too many self-made functions");
        CHARGE(COST(DEF));
        const int64_t f = FNS0 + 3 * (fnp + 1);
        SET(f, next);
        SET(f + 1, DS(dp - 1));
        SET(f + 2, DS(dp));
        SET(Tape::FNP, fnp + 1);
        SETDP(dp - 2);
        NEXT;
      }
      CASE(DOF) {
        const Value base = BASE_;
        const Value f = DS(dp), d = dp - 1;
        if (f < 1 || f > V(Tape::FNP)) HALT("dof: no such self-made function");
        const int64_t fi = FNS0 + 3 * f;
        const Value in = V(fi + 1), out = V(fi + 2);
        if (in > d) HALT("dof: missing inputs");
        const Value cp = V(Tape::CP);
        if (cp >= CS_CAP) HALT("call stack overflow");
        CHARGE(COST(DOF));
        SETDP(d);
        Cell* const nf = fr + 3;
        SETC(nf, V(fi));
        SETC(nf + 1, in < 0 ? base : d - in);
        SETC(nf + 2, out < 0 ? -1 : out);
        MOVE_FRAME(cp, 1);
        NEXT;
      }
      CASE(OLDQ) {
        const Value base = BASE_;
        Program p;
        if (!m.discovered_program(DS(dp), qp, &p)) HALT("oldq: no such program");
        if (lang.semantics().oldq_self_halts && p.start == m.running_start)
          HALT("oldq: the program under test");
        const Value cp = V(Tape::CP);
        if (cp >= CS_CAP) HALT("call stack overflow");
        CHARGE(COST(OLDQ));
        SETDP(dp - 1);
        Cell* const nf = fr + 3;
        SETC(nf, p.start);
        SETC(nf + 1, base);
        SETC(nf + 2, returns_at_end ? -2 - p.end : -1);
        MOVE_FRAME(cp, 1);
        NEXT;
      }
      CASE(DECLARED) {
        // no row of instructions.def: the checks and the cost are the declaration's
        const Value base = BASE_;
        const DeclaredProgram& p = lang.declared()[static_cast<size_t>(lang.info(static_cast<Token>(z)).aux)];
        if (p.m > dp) HALT("declared program: missing inputs");
        const Value cp = V(Tape::CP);
        if (cp >= CS_CAP) HALT("call stack overflow");
        CHARGE(lang.semantics().call_cost);
        Cell* const nf = fr + 3;
        SETC(nf, p.start);
        SETC(nf + 1, p.m < 0 ? base : dp - p.m);
        SETC(nf + 2, p.n < 0 ? -1 : p.n);
        MOVE_FRAME(cp, 1);
        NEXT;
      }

      // bias-shifting
      CASE2(INCQ, DECQ) {
        const Value i = DS(dp);
        if (!valid(i)) HALT("incQ/decQ: no such token");
        const int64_t pat = tp.pat0(V(Tape::CURP));
        const Value num = V(pat + 1 + i), sum = V(pat), nonzero = V(pat + 1);
        if (OP_OF_Z == Op::INCQ) {
          if (sum == VMAX) HALT("probability overflow");
          CHARGE(COST(INCQ));
          SET(pat + 1 + i, num + 1);
          SET(pat, sum + 1);
          if (num == 0) SET(pat + 1, nonzero + 1);
        } else {
          if (num < 1) HALT("decQ: probability already zero");
          if (num == 1 && nonzero <= 2) HALT("decQ: fewer than two tokens would remain");
          CHARGE(COST(DECQ));
          SET(pat + 1 + i, num - 1);
          SET(pat, sum - 1);
          if (num == 1) SET(pat + 1, nonzero - 1);
        }
        SET(Tape::BIASED, V(Tape::BIASED) + 1);
        NEXT;
      }
      CASE(BOOSTQ) {
        Program p;
        if (!m.discovered_program(DS(dp), qp, &p)) HALT("boostq: no such program");
        const Value len = p.end - p.start + 1 > 0 ? p.end - p.start + 1 : 0;
        const Value nq = lang.n_tokens();
        const int64_t pat = tp.pat0(V(Tape::CURP));
        const Value sum = V(pat);
        if (len > 0 && sum > VMAX - len * nq) HALT("probability overflow");
        CHARGE(len > 1 ? len : 1);
        Value nonzero = V(pat + 1);
        for (Value k = 0; k < len; ++k) {
          const Token tok = code[p.start + k];
          const Value num = V(pat + 1 + tok);
          if (num > VMAX - nq) HALT_CHARGED("probability overflow");  // unreachable: sum bounds num
          if (num == 0) ++nonzero;
          SET(pat + 1 + tok, num + nq);
        }
        SET(pat, sum + len * nq);
        SET(pat + 1, nonzero);
        SET(Tape::BIASED, V(Tape::BIASED) + 1);
        SETDP(dp - 1);
        NEXT;
      }
      CASE(PUSHPAT) {
        const Value patp = V(Tape::PATP);
        if (patp + 1 >= tp.limits().pats) HALT("too many search patterns");
        const Time cost = lang.n_tokens();
        CHARGE(cost);
        const int64_t from = tp.pat0(V(Tape::CURP)), to = tp.pat0(patp + 1);
        for (int64_t k = 0; k < int64_t{tp.max_token()} + 2; ++k) SET(to + k, V(from + k));
        SET(Tape::PATP, patp + 1);
        NEXT;
      }
      CASE(POPPAT) {
        const Value patp = V(Tape::PATP);
        if (patp < 1 || patp - 1 < V(Tape::CURP)) HALT("poppat: pattern in use or none left");
        STACK_CHECK(POPPAT);
        CHARGE(COST(POPPAT));
        SETDS(dp + 1, patp);
        SETDP(dp + 1);
        SET(Tape::PATP, patp - 1);
        NEXT;
      }
      CASE(SETPAT) {
        const Value x = DS(dp);
        if (x < 0 || x > V(Tape::PATP)) HALT("setpat: no such pattern");
        CHARGE(COST(SETPAT));
        SET(Tape::CURP, x);
        SETDP(dp - 1);
        NEXT;
      }

      CASE(DOMAIN) {
        // the time as Exec::t sees it, in a variable of its own so that `left` never has its
        // address taken
        Time tx = limit - (left + reserve);
        FLUSH_REGISTERS();
        const char* why = nullptr;
        const Flow f = call_domain_instruction<Goal>(
            domain_handlers[z], [&](Time& time) { return Exec(m, tp, log, time, limit); }, tx,
            why);
        // interrupted midway (a long simulation): it ran
        const bool charged = limit - tx != left + reserve;
        left = limit - tx - reserve;
        SYNC_DATA();
        if (f == Flow::HALT) HALT(why);
        if (f == Flow::INTERRUPT) {
          if (!charged) ++steps_left;
          EXIT(Stop::INTERRUPT);
        }
        if constexpr (kFoldedGoal) {
          if (left < 0) EXIT(Stop::INTERRUPT);  // it ran; its goal test does not fit
          if constexpr (!kRing) {
            // the test after it decides, not the one held from before the first instruction
            if (held_stop == Stop::SOLVED) {
              steps_left += held_steps;
              held_steps = 0;
              held_stop = Stop::STEPS;
            }
          }
          left -= reserve;  // the goal test after it (CHARGE's share in the other cases)
          if constexpr (!kRing) {
            if (goal(tp).solved) EXIT(Stop::SOLVED);
          }
        }
        NEXT;
      }
      CASE(COUNT)
        HALT("executed a value that is no instruction");
    }

  step_done:  // the goal test, charged like an instruction
    if constexpr (kFoldedGoal) {
      static_assert(!Goal::reads_registers && !may_test_at_end<Goal>());
      // (CHARGE has charged it)
      // run()'s loop has tested it where it could have changed (the domain instructions)
      if constexpr (kRing) {
        if (STEP_GOAL_TEST().solved && held_stop == Stop::STEPS) EXIT(Stop::SOLVED);
      }
      continue;
    }
    if constexpr (Goal::present) {
      if (at_end) continue;
      if constexpr (Goal::reads_registers) FLUSH_REGISTERS();
      const GoalTest g = STEP_GOAL_TEST();
      const Time test_cost = FREE_GOAL_TESTS ? 0 : g.cost;
      if (test_cost > left) EXIT(Stop::INTERRUPT);  // the instruction itself did run
      left -= test_cost;
      if (g.solved) EXIT(Stop::SOLVED);
    }
  }

  if constexpr (kFoldedGoal) {
    if (held_stop != Stop::STEPS) {
      if (held_stop == Stop::INTERRUPT) left += reserve;  // its goal test was not charged
      EXIT(held_stop);
    }
  }
  if constexpr (kRing) {
    // the turn's instruction is done (no request, halt, interruption or solution): next tape
    FLUSH_REGISTERS();
    ++executed;
    if (++at == call.n) at = 0;
    goto turn;
  }

done:
  FLUSH_REGISTERS();
  call.t = limit - (left + reserve);
  steps_left += held_steps;
  if constexpr (kRing) {
    call.steps += executed + static_cast<uint64_t>(turn_steps - steps_left);
    call.pos = at;
  } else {
    call.steps += static_cast<uint64_t>(turn_steps - steps_left);
  }
  return res;

#undef V
#undef SET
#undef SETC
#undef HALT
#undef CHARGE
#undef HALT_CHARGED
#undef NEED
#undef ROOM
#undef STACK_CHECKS_
#undef STACK_CHECK
#undef COST
#undef DS
#undef SETDS
#undef SETDP
#undef SETIP
#undef FLUSH_IP
#undef SET_FETCH_END
#undef MOVE_FRAME
#undef SYNC
#undef SYNC_DATA
#undef FLUSH_DP
#undef FLUSH_REGISTERS
#undef BASE_
#undef STEP_GOAL_TEST
#undef DS_CAP
#undef CS_CAP
#undef FREE_GOAL_TESTS
#undef LOWEST_TARGET
#undef RET_TOKEN
#undef DS_CODE_RETURNS
#undef FNS0
#undef EXIT
#undef DISPATCH
#undef LABEL
#undef CASE
#undef CASE2
#undef SHAPE
#undef NEXT
#undef OP_OF_Z
#undef END
  // clang-format on
}

// The loop for goal test Goal, as the Runners a Domain is built with.
template <class Goal>
inline constexpr Runners run_loop = {
    &run_loop_body<Goal, false, false>, &run_loop_body<Goal, true, false>,
    &run_loop_body<Goal, false, true>, Goal::present&& reads_domain_cells_only<Goal>()};

}  // namespace oops
