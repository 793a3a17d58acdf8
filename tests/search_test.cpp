// Try and the OOPS driver (docs/search.md).
#include "search/search.hpp"

#include <gtest/gtest.h>

#include "domains/registry.hpp"
#include "run/rundir/summary.hpp"
#include "search/split.hpp"
#include "split_rig.hpp"

namespace oops {
namespace {

// A toy language of two tokens with no declared code: the only way to solve 1^1 2^1 with a
// short prefix is `1toD 2toD`.
const char* kToy = R"toml(
name = "toy"
[language]
instructions = ["1toD", "2toD"]
[limits]
ds = 64
Ds = 64
cs = 8
fns = 8
pats = 2
[[tasks]]
domain = "symmetry"
instances = [1, 2]
)toml";

const char* kSmallSymmetry = R"toml(
name = "small-symmetry"
[language]
instructions = [
  "1toD", "2toD", "mvdsk", "xAD", "xSA",
  "c0", "c1", "c2", "c3", "c4", "c5", "inc", "dec", "by2", "add", "sub", "mul", "div", "powr",
  "eq", "geq", "grt", "and", "or", "not", "getq", "insq", "cpn", "cpnb", "up", "find", "mvn", "deln",
  "del", "clear", "dp2ds", "setdp", "ip2ds", "base", "fromD", "toD", "delD", "topf", "intopf",
  "outopf", "popf", "xmn", "ex", "xmnb", "outn", "outb", "inn", "innb",
  "jmp1", "pip", "ret", "rt0", "exec", "bsf", "bsjmp", "qot", "def", "dof", "oldq",
  "incQ", "decQ", "boostq", "pushpat", "poppat", "setpat",
]
declare = [
  "decl(-1, -1, defnp, c0 toD pushdp dec toD qot def up rt0 dec intpf cpn qot ret)",
  "decl(-1, -1, calltp, qot topf dof intpf cpn qot ret)",
  "decl(-1, -1, endnp, qot ret qot fromD cpnb fromD up delD fromD ex bsf ret)",
]
[limits]
ds = 1000
Ds = 1000
cs = 100
fns = 100
pats = 4
[[tasks]]
domain = "symmetry"
instances = [1, 30]
boost = ["c1", "c2"]
)toml";

// The runtime of `1toD 2toD` on n = 1 is 5 units: two instructions and two goal tests that read
// one and two Ds cells. Its probability in the fresh half is 1/2 * 1/2 * 1/2 = 1/8, so it fits
// exactly when floor(T/8) >= 5: T = 40, not T = 39 (the budget rule to the unit).
TEST(Try, BudgetRuleToTheUnit) {
  Experiment x = parse_experiment(kToy, "toy");
  Searcher s(x);
  const Addr a = s.model().a_frozen + 1;
  s.init_tape(0, a);
  s.set_T(39);
  EXPECT_FALSE(s.try_prefix(s.model().a_frozen, {0}, 0, 0, 0.5));
  s.set_T(40);
  EXPECT_TRUE(s.try_prefix(s.model().a_frozen, {0}, 0, 0, 0.5));
  EXPECT_EQ(s.model().a_frozen, 2);
  EXPECT_EQ(s.model().code[1], s.model().lang.token("1toD"));
  EXPECT_EQ(s.model().code[2], s.model().lang.token("2toD"));
}

// The same toy through the driver: T = 2, 4, ... so the first phase with floor(T/8) >= 5 is
// T = 64 (phase 6), found by the prolongation half (which for the first task starts where the
// fresh half does, docs/search.md).
TEST(Driver, ToyTaskSolvedAtPredictedPhase) {
  Experiment x = parse_experiment(kToy, "toy");
  Searcher s(x);
  TaskResult r = s.solve_next();
  ASSERT_TRUE(r.solved);
  EXPECT_EQ(r.T, 64);
  EXPECT_EQ(r.search, "fresh");  // no program to prolong yet
  EXPECT_EQ(s.model().lang.format(r.program), "1toD 2toD");
  EXPECT_EQ(r.start, 1);
  // n = 2: the prolongation `1toD 1toD 2toD 2toD` leaves 1 1 2 2 on top of Ds. It runs 6
  // instructions and goal tests reading 1+2+1+1+2+4 cells: 17 units at P = 1/2 * (1/2)^4 = 1/32,
  // so it fits first at floor(T/32) >= 17, T = 1024; no 3-token suffix and no cheaper fresh
  // program exists.
  TaskResult r2 = s.solve_next();
  ASSERT_TRUE(r2.solved);
  EXPECT_EQ(r2.search, "prolongation");
  EXPECT_EQ(r2.T, 1024);
  EXPECT_EQ(s.model().lang.format(r2.program), "1toD 2toD 1toD 1toD 2toD 2toD");
  EXPECT_EQ(s.model().lang.format(r2.new_tokens), "1toD 1toD 2toD 2toD");
  EXPECT_EQ(r2.start, 1);
}

// Every Try restores every tape of its ring bitwise, whether it succeeds or not.
TEST(Try, RestoresEveryTape) {
  Experiment x = parse_experiment(kSmallSymmetry, "small");
  Searcher s(x);
  const Addr a = s.model().a_frozen + 1;
  std::vector<size_t> ring = {0, 1, 2};
  for (Time T : {Time{1} << 10, Time{1} << 14, Time{1} << 17}) {
    for (size_t k : ring) s.init_tape(k, a);
    std::vector<uint64_t> before;
    for (size_t k : ring) before.push_back(s.tape(k).hash());
    s.set_T(T);
    s.try_prefix(s.model().a_frozen, ring, 2, 0, 0.5);
    for (size_t k = 0; k < ring.size(); ++k)
      EXPECT_EQ(s.tape(ring[k]).hash(), before[k]) << "T=" << T;
  }
}

std::string without_wall_times(nlohmann::json j) {
  for (auto& t : j["tasks"]) t.erase("wall_s");
  j["totals"].erase("wall_s");
  return j.dump();
}

// The first three 1^n2^n tasks: the same programs and counts on every run, and the figures
// recorded here (a behaviour signature: a change in them is a change of the search).
TEST(Driver, SmallSymmetryRunIsReproducible) {
  Experiment x = parse_experiment(kSmallSymmetry, "small");
  std::string first;
  for (int rep = 0; rep < 2; ++rep) {
    Searcher s(x);
    std::vector<TaskResult> results;
    for (int k = 0; k < 3; ++k) results.push_back(s.solve_next());
    nlohmann::json entries = nlohmann::json::array();
    for (const TaskResult& r : results) entries.push_back(task_json(s.model().lang, r));
    std::string sig = without_wall_times(make_summary(s, entries));
    if (rep == 0) {
      first = sig;
      const Language& L = s.model().lang;
      EXPECT_EQ(L.format(results[0].program), "c1 c1 c2 pip");
      EXPECT_EQ(results[0].T, Time{1} << 18);
      EXPECT_EQ(results[0].stats.tests, 6621u);  // the fresh half only (first_task = "fresh")
      EXPECT_EQ(L.format(results[1].program), "c1 c1 c2 c2 c1 bsf");
      EXPECT_EQ(results[1].search, "fresh");
      EXPECT_EQ(results[1].stats.tests, 71696u);
      EXPECT_EQ(L.format(results[2].program), "c1 c1 c1 c2 c2 c2 c1 bsf");
      EXPECT_EQ(results[2].stats.tests, 586659u);
      EXPECT_EQ(results[2].T, Time{1} << 27);
      EXPECT_EQ(s.model().discovered.size(), 3u);
    } else {
      EXPECT_EQ(sig, first);
    }
  }
}

// The parallel search splits the tree into jobs and merges them into exactly the sequential
// search's outcome: the same programs, T, and every counter, for any number of threads and any
// grain (0.3: the root's small children are the jobs; 1/4096: many small jobs at several depths).
TEST(Parallel, SameResultsAsSequentialForAnyThreadsAndGrain) {
  Experiment x = parse_experiment(kSmallSymmetry, "small");
  auto run3 = [&](int threads, double grain, uint64_t* jobs, uint64_t* from_jobs) {
    Searcher s(x);
    s.set_parallelism({.threads = threads, .split_fraction = grain, .split_budget = 0});
    nlohmann::json entries = nlohmann::json::array();
    for (int k = 0; k < 3; ++k) entries.push_back(task_json(s.model().lang, s.solve_next()));
    if (jobs) *jobs = s.jobs_handed_out();
    if (from_jobs) *from_jobs = s.solutions_from_jobs();
    return without_wall_times(make_summary(s, entries));
  };
  const std::string sequential = run3(1, 1.0 / 4096, nullptr, nullptr);
  for (int threads : {2, 3}) {
    for (double grain : {0.3, 1.0 / 16, 1.0 / 4096}) {
      uint64_t jobs = 0, from_jobs = 0;
      EXPECT_EQ(run3(threads, grain, &jobs, &from_jobs), sequential)
          << threads << " threads, grain " << grain;
      EXPECT_GT(jobs, 100u);
      EXPECT_GT(from_jobs, 0u) << "no solution was found inside a job";
    }
  }
}

// Each solution is frozen: a later program may not change it, and q^n grows with prolongations.
TEST(Driver, FreezesSolutionsAndRecordsPrograms) {
  Experiment x = parse_experiment(kSmallSymmetry, "small");
  Searcher s(x);
  TaskResult r1 = s.solve_next();
  const Model& m = s.model();
  EXPECT_EQ(m.a_frozen, r1.start + static_cast<Addr>(r1.program.size()) - 1);
  EXPECT_EQ(m.discovered.size(), 1u);
  EXPECT_EQ(m.discovered[0].start, 34);
  EXPECT_EQ(m.discovered[0].end, m.a_frozen);
  std::vector<Token> frozen(m.code.begin() + 34, m.code.begin() + m.a_frozen + 1);
  TaskResult r2 = s.solve_next();
  std::vector<Token> still(m.code.begin() + 34,
                           m.code.begin() + 34 + static_cast<long>(frozen.size()));
  EXPECT_EQ(still, frozen);
  EXPECT_EQ(r2.start,
            r2.search == "fresh" ? r1.start + static_cast<Addr>(r1.program.size()) : r1.start);
}

// The non-incremental baseline freezes nothing: every task starts from the initial code.
TEST(Driver, LsearchBaselineKeepsNothing) {
  Experiment x = parse_experiment(kToy, "toy");
  x.search.incremental = false;
  Searcher s(x);
  TaskResult r1 = s.solve_next();
  ASSERT_TRUE(r1.solved);
  EXPECT_EQ(r1.search, "fresh");
  // the whole budget goes to fresh programs: P = 1/4, so 5 units fit at T = 32 (phase 5)
  EXPECT_EQ(r1.T, 32);
  EXPECT_EQ(s.model().a_frozen, 0);
  EXPECT_TRUE(s.model().discovered.empty());
  TaskResult r2 = s.solve_next();
  ASSERT_TRUE(r2.solved);
  EXPECT_EQ(r2.start, 1);
}

// Parts of running jobs (JobWalk::give_part) keep the sequential search's outcome: here every job
// gives a part at every other Try invocation, whether a worker waits or not, so that parts are
// given at every depth, from batches and from parts, of prefixes whose distributions the
// metasearch instructions changed (and of rings of two tasks), many of them without children.
TEST(Parallel, PartsGivenAtEveryPollKeepTheSequentialSearch) {
  const Experiment x = parse_experiment(kSmallSymmetry, "small");
  uint64_t parts = 0, from_parts = 0;
  for (const std::vector<size_t>& ring : {std::vector<size_t>{0}, std::vector<size_t>{0, 1}}) {
    for (int phase = 10; phase <= 22; phase += 3) {
      for (double split : {1.0 / 64, 1.0 / 4096}) {
        test::SplitHalf half(x, ring, phase);
        const HalfPhase& h = half.h;
        JobQueue q(half.coord.setup(h));
        q.want_parts_always();
        std::vector<std::unique_ptr<Try>> workers;
        for (int i = 0; i < 3; ++i) {
          workers.push_back(std::make_unique<Try>(x));
          workers.back()->set_poll_every_power(1);
        }
        SplitCounts counts;
        test::NeverStop monitor;
        const bool split_solved =
            search_split(half.coord, h, monitor, h.P * split, q,
                         [&](JobQueue& jobs) {
                           std::vector<std::thread> ts;
                           for (auto& w : workers) {
                             w->adopt(jobs.setup());
                             ts.emplace_back([&w, &jobs] { run_jobs(*w, jobs); });
                           }
                           return test::as_executors(std::move(ts));
                         },
                         counts, {});
        const std::string where = "phase " + std::to_string(phase) + ", ring of " +
                                  std::to_string(ring.size()) + ", split " + std::to_string(split);
        half.expect_same(split_solved, where);
        parts += counts.parts_given;
        from_parts += counts.solutions_from_parts;
      }
    }
  }
  EXPECT_GT(parts, 1000u);
  EXPECT_GT(from_parts, 0u);
}

}  // namespace
}  // namespace oops
