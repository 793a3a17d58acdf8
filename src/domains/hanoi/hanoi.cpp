// Towers of Hanoi. Pegs S, A, D are the numbers 1, 2, 3 in the three ds cells directly below the
// top of ds (ds[dp-3], ds[dp-2], ds[dp-1]; ds[dp] is the disk count): with the paper's
// base-relative addressing the published solver fails, with this one it is universal
// (docs/semantics.md, "Towers of Hanoi").
#include "domains/hanoi/hanoi.hpp"

#include "machine/exec.hpp"
#include "machine/interpreter_loop.hpp"

namespace oops {

namespace {

// The domain, read as a plain pointer (Hanoi::instance() tests a guard on every call).
const Domain* const hanoi_domain = &Hanoi::instance();

// The instructions are always inlined where the loop compiles them in (HanoiGoal).
[[gnu::always_inline]] inline bool on_hanoi_tape(Exec& x) { return x.tape.domain == hanoi_domain; }

[[gnu::always_inline]] inline Flow mvdsk(Exec& x) {
  if (!on_hanoi_tape(x)) return x.halt("mvdsk: this task has no pegs");
  const Value dp = x.dp();
  if (dp < 4) return x.halt("mvdsk: needs S, A, D and n on ds");
  const Value s = x.ds(dp - 3), d = x.ds(dp - 1);
  if (s < 1 || s > 3 || d < 1 || d > 3) return x.halt("mvdsk: not a peg");
  if (s == d) return x.halt("mvdsk: source is the destination");
  const Tape& tp = x.tape;
  const Value ts = x.dom(Hanoi::top(tp, s)), td = x.dom(Hanoi::top(tp, d));
  if (ts == 0) return x.halt("mvdsk: source peg is empty");
  const Value disk = x.dom(Hanoi::slot(tp, s, ts));
  if (td > 0 && x.dom(Hanoi::slot(tp, d, td)) < disk)
    return x.halt("mvdsk: bigger disk onto smaller");
  if (!x.charge(1)) return Flow::INTERRUPT;
  x.set_dom(Hanoi::top(tp, s), ts - 1);
  x.set_dom(Hanoi::slot(tp, d, td + 1), disk);
  x.set_dom(Hanoi::top(tp, d), td + 1);
  x.set_dom(Hanoi::moves(tp), x.dom(Hanoi::moves(tp)) + 1);
  return Flow::CONTINUE;
}

// swaps ds[dp-4+i] and ds[dp-4+j] (i, j in 1..3 = S, A, D); a template so that each of xSA and
// xAD is one function
template <int i, int j>
[[gnu::always_inline]] inline Flow swap_pegs(Exec& x, const char* name) {
  if (!on_hanoi_tape(x)) return x.halt(name);
  const Value dp = x.dp();
  if (dp < 4) return x.halt("xSA/xAD: needs S, A, D and n on ds");
  if (!x.charge(1)) return Flow::INTERRUPT;
  const Value a = x.ds(dp - 4 + i), b = x.ds(dp - 4 + j);
  x.set_ds(dp - 4 + i, b);
  x.set_ds(dp - 4 + j, a);
  return Flow::CONTINUE;
}

[[gnu::always_inline]] inline Flow xsa(Exec& x) {
  return swap_pegs<1, 2>(x, "xSA: this task has no pegs");
}
[[gnu::always_inline]] inline Flow xad(Exec& x) {
  return swap_pegs<2, 3>(x, "xAD: this task has no pegs");
}

// solved when pegs 1 and 2 are empty (all disks on peg 3); the test costs 1
struct HanoiGoal {
  static constexpr bool present = true;
  static constexpr bool reads_registers = false;  // the pegs only
  static constexpr Time domain_cells_cost = 1;  // the pegs are domain cells (interpreter_loop.hpp)
  using inlined_instructions = InlinedInstructions<mvdsk, xsa, xad>;  // the whole domain
  const Cell *top1, *top2;  // the top pointers of pegs 1 and 2
  explicit HanoiGoal(const Tape& tp)
      : top1(tp.dom_cells() + Hanoi::top(tp, 1)), top2(tp.dom_cells() + Hanoi::top(tp, 2)) {}
  GoalTest operator()(const Tape&) const {
    return {top1->v == 0 && top2->v == 0, domain_cells_cost};
  }
};

}  // namespace

Hanoi::Hanoi() : Domain(run_loop<HanoiGoal>) {}

const Hanoi& Hanoi::instance() {
  static const Hanoi h;
  return h;
}

std::vector<DomainInstruction> Hanoi::instructions() const {
  return {
      {"mvdsk", mvdsk, 0, 0, "( S A D n -- S A D n ) move the top disk of peg S to peg D"},
      {"xSA", xsa, 0, 0, "( S A D n -- A S D n ) swap the entries for S and A"},
      {"xAD", xad, 0, 0, "( S A D n -- S D A n ) swap the entries for A and D"},
  };
}

void Hanoi::check_instance(int64_t n) const {
  if (n < 1 || n > 62) throw Error("hanoi: instance n = " + std::to_string(n) + " is not in 1..62");
}

void Hanoi::init(Tape& tp, int64_t n) const {
  for (int64_t k = 0; k < state_cells(n); ++k) tp.init_set(tp.dom0() + k, 0);
  for (int64_t k = 1; k <= n; ++k) tp.init_set(tp.dom0() + slot(tp, 1, k), n - k + 1);
  tp.init_set(tp.dom0() + top(tp, 1), n);
  const Value inputs[] = {1, 2, 3, n};
  for (int k = 0; k < 4; ++k) tp.init_set(tp.ds0() + 1 + k, inputs[k]);
  tp.init_set(Tape::DP, 4);
}

bool Hanoi::solved(const Tape& tp, Time* cost) const {
  const GoalTest g = HanoiGoal(tp)(tp);
  *cost += g.cost;
  return g.solved;
}

nlohmann::json Hanoi::results(const Tape& tp) const {
  return {{"moves", tp.get(tp.dom0() + moves(tp))}};
}

}  // namespace oops
