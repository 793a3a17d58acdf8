// run(): the interpreter loop of interpreter_loop.hpp, with the task domain's goal test.
#include "machine/interpreter.hpp"

#include "machine/domain.hpp"
#include "machine/interpreter_loop.hpp"

namespace oops {

const char* stop_name(Stop s) {
  switch (s) {
    case Stop::REQUEST:
      return "request";
    case Stop::HALT:
      return "halted";
    case Stop::INTERRUPT:
      return "out of time";
    case Stop::SOLVED:
      return "solved";
    case Stop::STEPS:
      return "steps";
  }
  return "?";
}

namespace {

// the domain's goal test through its virtual solved()
struct VirtualGoal {
  static constexpr bool present = true;
  static constexpr bool reads_registers = true;  // a domain's solved() may read anything
  const Domain* domain;
  bool at_end;
  explicit VirtualGoal(const Tape& tp)
      : domain(tp.domain), at_end(tp.domain->goal_timing() == GoalTiming::AT_END) {}
  GoalTest operator()(const Tape& tp) const {
    Time cost = 0;
    const bool ok = domain->solved(tp, &cost);
    return {ok, cost};
  }
};

// a ring whose tapes have different domains (or some none): each tape's own test, none costing 0
struct MixedGoal {
  static constexpr bool present = true;
  static constexpr bool reads_registers = true;
  const Domain* domain;
  bool at_end;
  explicit MixedGoal(const Tape& tp)
      : domain(tp.domain), at_end(tp.domain && tp.domain->goal_timing() == GoalTiming::AT_END) {}
  GoalTest operator()(const Tape& tp) const {
    Time cost = 0;
    const bool ok = domain && domain->solved(tp, &cost);
    return {ok, cost};
  }
};

// a tape without a domain: no goal test, nothing charged
struct NoGoal {
  static constexpr bool present = false;
  static constexpr bool reads_registers = false;
  explicit NoGoal(const Tape&) {}
  GoalTest operator()(const Tape&) const { return {false, 0}; }
};

// The domain's own loop, or the one that calls solved(): for a domain without one, and for one
// whose loop charges goal tests under semantics that make them free.
const Runners& domain_loop(const Language& lang, const Domain& d) {
  const Runners& own = d.runners();
  if (!own.untraced || (own.charges_goal_tests && lang.semantics().free_goal_tests))
    return run_loop<VirtualGoal>;
  return own;
}

}  // namespace

RunResult run(const Model& m, Addr qp, Tape& tp, UndoLog& log, Time& t, Time limit,
              int64_t max_steps, uint64_t& steps, TraceSink* trace) {
  const Runners& r = !tp.domain ? run_loop<NoGoal> : domain_loop(m.lang, *tp.domain);
  Tape* const tapes[] = {&tp};
  const size_t ring[] = {0};
  LoopCall call{.m = &m,
                .log = &log,
                .tapes = tapes,
                .ring = ring,
                .n = 1,
                .qp = qp,
                .t = t,
                .limit = limit,
                .max_steps = max_steps,
                .steps = steps,
                .trace = trace};
  const RunResult res = (trace ? r.traced : r.untraced)(call);
  t = call.t;
  steps = call.steps;
  return res;
}

Runner ring_runner(const Language& lang, Tape* const* tapes, const size_t* ring, size_t n) {
  auto own = [&](const Domain* d) {
    return !d ? run_loop<NoGoal>.ring : domain_loop(lang, *d).ring;
  };
  const Runner r = own(n > 0 ? tapes[ring[0]]->domain : nullptr);
  for (size_t k = 1; k < n; ++k)
    if (own(tapes[ring[k]]->domain) != r) return run_loop<MixedGoal>.ring;
  return r;
}

}  // namespace oops
