// The interpreter step loop (docs/semantics.md, "One instruction"): fetch (code in q or on ds),
// quote mode, pre-charge of the cost against the prefix's limit, execute, goal test with its cost.
// The loop itself is machine/interpreter_loop.hpp; run() picks the instance of it for the tape's
// domain.
#pragma once

#include <cstdint>

#include "machine/model.hpp"
#include "machine/tape.hpp"

namespace oops {

enum class Stop : uint8_t {
  REQUEST,    // ip = qp+1: the program asks for one more token
  HALT,       // illegal use or a domain halt; `reason` says which
  INTERRUPT,  // the next instruction (or goal test) would exceed the limit
  SOLVED,     // the goal test holds
  STEPS,      // max_steps instructions executed, none of the above
};
const char* stop_name(Stop s);

struct RunResult {
  Stop stop;
  const char* reason = nullptr;  // for HALT
};

// Called before each instruction with the address and token about to execute.
class TraceSink {
 public:
  virtual ~TraceSink() = default;
  virtual void step(const Model& m, const Tape& tp, Addr ip, Token z) = 0;
  // Called once when the run that step() watched has ended.
  virtual void finish(const Model& /*m*/, const Tape& /*tp*/) {}
};

// One call of an instance of the interpreter loop (a Runner): it runs the ring of tapes
// tapes[ring[0..n-1]] on code q[1..qp] from ring position `pos`, the tapes taking turns of one
// instruction each while n > 1, as Try interleaves a ring of tasks. Before each turn of a ring of
// n > 1, a tape whose ip is qp+1 stops it with REQUEST (its next fetch would be the request); a
// halt, an interruption or a solved goal test stops it too, so a ring of n > 1 never returns
// STEPS. A ring of one is run()'s single tape, for at most max_steps instructions (n > 1 ignores
// max_steps). On return `pos` is the position of the tape that stopped the ring; t and steps have
// grown by what all turns together charged and executed, as run() counts them per call, and
// every tape's state is in its cells. A caller that runs many prefixes (Try) keeps one LoopCall
// and sets what changes between calls; the loop reads the call's fields from it instead of taking
// a dozen arguments on every call.
struct LoopCall {
  const Model* m = nullptr;
  UndoLog* log = nullptr;
  Tape* const* tapes = nullptr;
  const size_t* ring = nullptr;
  size_t n = 0;
  size_t pos = 0;
  Addr qp = 0;
  Time t = 0;  // the prefix's time so far; never exceeds limit
  Time limit = 0;
  int64_t max_steps = INT64_MAX;
  uint64_t steps = 0;
  TraceSink* trace = nullptr;  // every step reported to it (the traced instance only)
};
using Runner = RunResult (*)(LoopCall& call);
// The loop compiled for one goal test: `untraced` and `traced` run a ring of one (run()), the
// first with trace == nullptr (so that it tests for none, per step or per call), the second
// reporting every step; `ring` runs rings of any size, untraced (Try).
// A loop whose goal test has a constant cost folds it into the instructions' charges
// (charges_goal_tests): run() and ring_runner() use it only where goal tests are charged.
struct Runners {
  Runner untraced = nullptr;
  Runner traced = nullptr;
  Runner ring = nullptr;
  bool charges_goal_tests = false;
};

// Runs tape `tp` on code q[1..qp] (and code on its ds) for at most max_steps instructions.
// t is the prefix's time so far and grows by each instruction's and goal test's cost; it never
// exceeds `limit`. Every tape write goes through `log`. `steps` counts executed instructions.
RunResult run(const Model& m, Addr qp, Tape& tp, UndoLog& log, Time& t, Time limit,
              int64_t max_steps, uint64_t& steps, TraceSink* trace = nullptr);

// The ring Runner for the ring tapes[ring[0..n-1]] and for every ring of some of its tapes: the
// loop with the goal test compiled for their domain if they share one, else one that asks each
// tape's domain.
Runner ring_runner(const Language& lang, Tape* const* tapes, const size_t* ring, size_t n);

}  // namespace oops
