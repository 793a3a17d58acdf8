// The interpreter step loop (spec §10.3): fetch (code in q or on ds), quote mode, pre-charge of the
// cost against the prefix's limit, execute, goal test with its cost. The loop itself is
// machine/interpreter_loop.hpp; run() picks the instance of it for the tape's domain.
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

// An instance of the interpreter loop with run()'s contract, for the tapes of one domain.
using Runner = RunResult (*)(const Model& m, Addr qp, Tape& tp, UndoLog& log, Time& t, Time limit,
                             int64_t max_steps, uint64_t& steps, TraceSink* trace);
// The loop compiled for one goal test, twice: `untraced` requires trace == nullptr (so that it
// tests for none, per step or per call), `traced` reports every step.
struct Runners {
  Runner untraced = nullptr;
  Runner traced = nullptr;
};

// Runs tape `tp` on code q[1..qp] (and code on its ds) for at most max_steps instructions.
// t is the prefix's time so far and grows by each instruction's and goal test's cost; it never
// exceeds `limit`. Every tape write goes through `log`. `steps` counts executed instructions.
RunResult run(const Model& m, Addr qp, Tape& tp, UndoLog& log, Time& t, Time limit,
              int64_t max_steps, uint64_t& steps, TraceSink* trace = nullptr);

}  // namespace oops
