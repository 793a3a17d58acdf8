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

}  // namespace
}  // namespace oops
