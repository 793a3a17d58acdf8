// Interpreter throughput on the published solvers (spec §8.5), in OOPS time units per second of
// CPU time (per core; the rates use CPU time, which a busy machine disturbs less than wall time).
//
//   ./build/oops_bench                      # all workloads
//   ./build/oops_bench --benchmark_filter=Hanoi --benchmark_repetitions=5
//
// The Model and the task tape are built once; each iteration runs the program from its start and
// then restores the tape through the undo log, like Try does. An iteration whose time units,
// instruction count or domain result differ from the known deterministic values is an error.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "domains/domain.hpp"
#include "machine/interpreter.hpp"
#include "machine/model.hpp"
#include "run/experiment.hpp"

namespace {

using namespace oops;

// The published Hanoi solver of spec §8.5 (frozen as q^1), the 1^n2^n solver (q^2), and the
// program that boosts q^2 and builds the recursion from it.
const char* const HANOI_P5 =
    "defnp 2toD grt c2 c2 endnp boostq delD delD bsf 2toD fromD delD delD delD fromD bsf by2 bsf "
    "by2 fromD delD delD fromD cpnb bsf";
const char* const SYMMETRY_SOLVER = "defnp c1 calltp c2 endnp";
const char* const HANOI_ELEGANT = "c3 dec boostq defnp c4 calltp c3 c5 calltp endnp";

// One task ready to run: the Model with the frozen programs, and the tape at its initial state.
struct Workload {
  std::unique_ptr<Model> model;
  std::unique_ptr<Tape> tape;
  Addr qp = 0;
  const Domain* domain = nullptr;

  // Like execute_programs (src/run/exec.cpp): every program but the last is frozen as q^1, q^2,
  // ...; the last one is placed after them and runs on instance n of the experiment's last family.
  Workload(const std::string& experiment, const std::vector<std::string>& programs, int64_t n) {
    Experiment x = load_experiment(experiment);
    model = std::make_unique<Model>(x.language(), x.limits);
    Model& m = *model;
    std::vector<std::vector<Token>> parsed;
    for (const std::string& p : programs) parsed.push_back(m.lang.parse(p));
    for (size_t k = 0; k + 1 < parsed.size(); ++k) {
      const Addr start = m.freeze(parsed[k]);
      m.a_last = start;
      m.record_solution(start);
    }
    const Addr start = m.a_frozen + 1;
    for (size_t k = 0; k < parsed.back().size(); ++k)
      m.set_code(start + static_cast<Addr>(k), parsed.back()[k]);
    qp = start + static_cast<Addr>(parsed.back().size()) - 1;
    m.running_start = start;
    const size_t family = x.families.size() - 1;
    domain = x.families[family].domain;
    tape = std::make_unique<Tape>(make_task_tape(m.limits, m.lang.max_token(), domain, n));
    init_task_tape(*tape, start, x.initial_pattern(m.lang, family));
  }
};

struct Expected {
  Time units;
  uint64_t steps;
  const char* result_key;  // a domain result to check, or nullptr
  int64_t result;
};

// Runs `w` once per iteration and undoes it; reports units/s and instructions/s. With
// `stepwise`, run() executes one instruction per call, as Try does when it interleaves a ring of
// several tasks (spec §4.6): that measures the cost of entering and leaving the loop.
void run_workload(benchmark::State& state, Workload& w, const Expected& e, bool stepwise = false) {
  UndoLog log;
  const Time limit = 100000000000;
  auto once = [&](Time& t, uint64_t& steps) {
    log.next_epoch();  // a fresh epoch, so that every cell written is saved again
    const size_t mark = log.mark();
    t = 0;
    steps = 0;
    RunResult r;
    do {
      r = run(*w.model, w.qp, *w.tape, log, t, limit, stepwise ? 1 : INT64_MAX, steps);
    } while (r.stop == Stop::STEPS);
    bool ok = r.stop == Stop::SOLVED && t == e.units && steps == e.steps;
    if (ok && e.result_key) ok = w.domain->results(*w.tape).value(e.result_key, int64_t{-1}) == e.result;
    log.undo_to(mark);
    return ok;
  };

  // check once, outside the timing, that the undo log restores the tape exactly
  const uint64_t before = w.tape->hash();
  Time t;
  uint64_t steps;
  if (!once(t, steps)) {
    state.SkipWithError(("unexpected result: " + std::to_string(t) + " units, " +
                         std::to_string(steps) + " instructions")
                            .c_str());
    return;
  }
  if (w.tape->hash() != before) {
    state.SkipWithError("the undo log did not restore the tape");
    return;
  }

  Time units = 0;
  uint64_t instructions = 0;
  for (auto _ : state) {
    if (!once(t, steps)) {
      state.SkipWithError(("unexpected result: " + std::to_string(t) + " units, " +
                           std::to_string(steps) + " instructions")
                              .c_str());
      return;
    }
    units += t;
    instructions += steps;
  }
  state.counters["units/s"] = benchmark::Counter(static_cast<double>(units), benchmark::Counter::kIsRate);
  state.counters["instr/s"] =
      benchmark::Counter(static_cast<double>(instructions), benchmark::Counter::kIsRate);
  state.counters["units"] = static_cast<double>(e.units);
}

// Towers of Hanoi, n = 20: the elegant solver built on q^1 (P5) and q^2 (1^n2^n), 2^20 - 1 moves.
void BM_Hanoi20(benchmark::State& state) {
  static Workload w("hanoi", {HANOI_P5, SYMMETRY_SOLVER, HANOI_ELEGANT}, 20);
  run_workload(state, w, {49282946, 19922912, "moves", 1048575});
}
BENCHMARK(BM_Hanoi20)->Unit(benchmark::kMillisecond);

// 1^n2^n, n = 30: the published solver, a short run repeated many times.
void BM_Symmetry30(benchmark::State& state) {
  static Workload w("symmetry", {SYMMETRY_SOLVER}, 30);
  run_workload(state, w, {2597, 399, nullptr, 0});
}
BENCHMARK(BM_Symmetry30)->Unit(benchmark::kMicrosecond);

// The same, one instruction per call of run().
void BM_Symmetry30Stepwise(benchmark::State& state) {
  static Workload w("symmetry", {SYMMETRY_SOLVER}, 30);
  run_workload(state, w, {2597, 399, nullptr, 0}, true);
}
BENCHMARK(BM_Symmetry30Stepwise)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
