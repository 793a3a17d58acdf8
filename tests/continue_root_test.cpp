// Continuing a long root run across phases (continue_root, src/search/search.cpp): Hanoi n = 16
// as a prolongation of the published solver, which runs about 3 million units on 16 disks, so
// that the prolongation half's root is interrupted in the phases up to T = 2^22 and solves the
// task at T = 2^23. With continuation, every phase goes on from where the previous one's root run
// stopped; the task must end with the same result and the same counters as without, for one and
// for two threads, and when it is resumed from a checkpoint taken in the middle.
#include <gtest/gtest.h>

#include <memory>
#include <optional>

#include "domains/registry.hpp"
#include "search/root_ahead.hpp"
#include "search/search.hpp"

namespace oops {
namespace {

constexpr int64_t kDisks = 16;

// The state `oops run hanoi` would have before Hanoi n = kDisks if the published programs were its
// solutions: q^1 and q^2 as in the bench (hanoi-solver-20), q^3 the Hanoi solver, a_last at q^3.
SearchState before_hanoi(const Experiment& x) {
  const Model m(x.language(), x.limits);
  SearchState st;
  st.tasks = x.tasks();
  FrozenCode& f = st.frozen;
  f.code.assign(m.code.begin() + 1, m.code.begin() + m.a_frozen + 1);
  for (const char* p :
       {"defnp 2toD grt c2 c2 endnp boostq delD delD bsf 2toD fromD delD delD delD fromD bsf by2 "
        "bsf by2 fromD delD delD fromD cpnb bsf",
        "defnp c1 calltp c2 endnp", "c3 dec boostq defnp c4 calltp c3 c5 calltp endnp"}) {
    const Addr start = f.a_frozen() + 1;
    for (Token z : m.lang.parse(p)) f.code.push_back(z);
    f.discovered.push_back({start, f.a_frozen()});
  }
  f.a_last = f.discovered.back().start;
  st.next = st.tasks.size();
  for (size_t k = 0; k < st.tasks.size(); ++k)
    if (st.tasks[k].family == x.family_of("hanoi") && st.tasks[k].instance == kDisks) st.next = k;
  return st;
}

// Stops the search at the end of phase `stop_T` and keeps the state there (a checkpoint).
class StopAfter : public SearchObserver {
 public:
  StopAfter(Time stop_T) : stop_T_(stop_T) {}
  void phase_finished(const TaskResult&, Time T, const SearchStats&) override {
    if (T == stop_T_ && searcher) {
      checkpoint = searcher->state();
      searcher->request_stop();
    }
  }
  Searcher* searcher = nullptr;
  std::optional<SearchState> checkpoint;

 private:
  Time stop_T_;
};

void expect_same_task(const TaskResult& a, const TaskResult& b, const char* what) {
  EXPECT_EQ(a.solved, b.solved) << what;
  EXPECT_EQ(a.T, b.T) << what;
  EXPECT_EQ(a.search, b.search) << what;
  EXPECT_EQ(a.start, b.start) << what;
  EXPECT_EQ(a.program, b.program) << what;
  SearchStats::fields(
      [&](const char* name, auto x, auto y) { EXPECT_EQ(x, y) << what << ": " << name; }, a.stats,
      b.stats);
  EXPECT_EQ(a.results, b.results) << what;
}

TEST(ContinueRoot, SameTaskResultWithAndWithoutContinuing) {
  const Experiment x = load_experiment("hanoi");
  const SearchState st = before_hanoi(x);
  ASSERT_LT(st.next, st.tasks.size());

  Searcher plain(x);
  plain.restore(st);
  plain.set_continue_root(false);
  const TaskResult from_start = plain.solve_next();
  ASSERT_TRUE(from_start.solved);
  ASSERT_EQ(from_start.search, "prolongation");
  ASSERT_GE(from_start.T, Time{1} << 20) << "the root run must need several phases";
  EXPECT_EQ(plain.skipped().instructions, 0u);
  EXPECT_EQ(from_start.work.instructions, from_start.stats.instructions);
  EXPECT_EQ(from_start.work.time_units, from_start.stats.time_units);

  for (int threads : {1, 2}) {
    Searcher s(x);
    s.restore(st);
    s.set_parallelism({.threads = threads,
                       .split_fraction = 1.0 / 4096,
                       .split_budget = 0});  // every phase in parallel
    const TaskResult continued = s.solve_next();
    expect_same_task(continued, from_start, threads == 1 ? "1 thread" : "2 threads");
    // it did continue: most of the root runs were skipped, and the work says so
    EXPECT_GT(s.skipped().instructions, from_start.stats.instructions / 4);
    EXPECT_EQ(continued.work.instructions, continued.stats.instructions - s.skipped().instructions);
    EXPECT_EQ(continued.work.time_units, continued.stats.time_units - s.skipped().time_units);
  }

  // stopped at the end of a phase in the middle and resumed from its state (a checkpoint carries
  // no snapshot: the first phase after it runs its root from the start)
  StopAfter stop(Time{1} << 20);
  Searcher first(x, &stop);
  stop.searcher = &first;
  first.restore(st);
  const TaskResult stopped = first.solve_next();
  ASSERT_TRUE(stopped.stopped);
  ASSERT_TRUE(stop.checkpoint.has_value());
  Searcher resumed(x);
  resumed.restore(*stop.checkpoint);
  expect_same_task(resumed.solve_next(), from_start, "resumed");
}

// One task's phases as the driver runs its prolongation half (Searcher::solve_next), on a Try
// of its own: the phase that solves it, and the Try's counters then.
struct Phases {
  bool solved = false;
  Time T = 0;
};
Phases run_prolongation(Try& t, size_t task, int max_phase) {
  const Model& m = t.model();
  for (int phase = 1; phase <= max_phase; ++phase) {
    t.set_T(Time{1} << phase);
    const HalfPhase h{m.a_frozen, m.a_last, {task}, 0, 0.5};
    t.begin_half(h);
    const bool solved = t.search(h.root, h.ring, h.first, 0, h.P);
    t.end_half();
    if (solved) return {true, t.T()};
  }
  return {false, t.T()};
}

// The root run computed ahead (root_ahead.hpp) is taken where a phase's budget covers it, and
// nothing the search counts changes; one computed for other code is never taken.
TEST(RootAhead, AStateComputedAheadChangesNoCount) {
  const Experiment x = load_experiment("hanoi");
  const SearchState st = before_hanoi(x);
  ASSERT_LT(st.next, st.tasks.size());
  auto make_try = [&] {
    auto t = std::make_unique<Try>(x);
    t->model().restore(st.frozen);
    return t;
  };
  const auto plain = make_try();
  const Phases p = run_prolongation(*plain, st.next, 30);
  ASSERT_TRUE(p.solved);
  ASSERT_GE(p.T, Time{1} << 20);

  // the run of the same task, start and code, computed to its end before the search begins
  // (wait_until_idle: the ahead thread only runs while a driver is in a root run)
  for (const bool same_code : {true, false}) {
    RootAhead ahead(x);
    FrozenCode frozen = st.frozen;
    if (!same_code) frozen.code.back() = frozen.code.front();  // another program
    ahead.aim(st.next, st.tasks[st.next], frozen.a_last, frozen, p.T);
    ahead.set_driver_in_root(true);
    ahead.wait_until_idle();
    ahead.set_driver_in_root(false);
    const auto t = make_try();
    t->set_root_ahead(&ahead);
    const Phases q = run_prolongation(*t, st.next, 30);
    const char* what = same_code ? "same code" : "other code";
    EXPECT_EQ(q.solved, p.solved) << what;
    EXPECT_EQ(q.T, p.T) << what;
    SearchStats::fields(
        [&](const char* name, auto a, auto b) { EXPECT_EQ(a, b) << what << ": " << name; },
        t->stats(), plain->stats());
    EXPECT_EQ(t->solved_results()[st.next], plain->solved_results()[st.next]) << what;
    if (same_code) {
      EXPECT_GT(ahead.states_taken(), 0u);
      // the phases skipped what the thread ahead ran, nearly all of the last root run
      EXPECT_GT(t->skipped().instructions, plain->skipped().instructions);
    } else {
      EXPECT_EQ(ahead.states_taken(), 0u);
      EXPECT_EQ(t->skipped().instructions, plain->skipped().instructions);
    }
  }
}

// Two tasks in a row solved by the solver at the root, with the next task's root run computed
// ahead and without: the same results and counters (whether any state was taken depends on the
// threads' timing; the test above takes them deterministically).
TEST(RootAhead, RootRunsAheadGiveTheSameTasks) {
  const Experiment x = load_experiment("hanoi");
  const SearchState st = before_hanoi(x);
  ASSERT_LT(st.next + 1, st.tasks.size());
  std::vector<TaskResult> results[2];
  for (const bool ahead : {false, true}) {
    Searcher s(x);
    s.restore(st);
    s.set_parallelism({.threads = 2, .root_ahead = ahead});
    for (int k = 0; k < 2; ++k) results[ahead].push_back(s.solve_next());
  }
  for (size_t k = 0; k < 2; ++k) {
    ASSERT_TRUE(results[0][k].solved);
    EXPECT_EQ(results[0][k].search, "prolongation");
    expect_same_task(results[1][k], results[0][k], k == 0 ? "first task" : "second task");
  }
}

}  // namespace
}  // namespace oops
