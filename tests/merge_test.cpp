// The merge of a split phase (src/search/merge.hpp; docs/search.md, "Threads"): the sequential
// search's outcome and counters from jobs that finished in any order.
#include "search/merge.hpp"

#include <gtest/gtest.h>

namespace oops {
namespace {

SearchStats stats(uint64_t k) { return {k, 2 * k, 3 * k, static_cast<Time>(4 * k)}; }

// Three jobs handed out after the coordinator had counted 10, 20 and 30; each job counts 1, 2, 3.
std::vector<Job> three_jobs() {
  std::vector<Job> jobs(3);
  for (size_t i = 0; i < jobs.size(); ++i) jobs[i].before = stats(10 * (i + 1));
  return jobs;
}

JobResult result(uint64_t k, bool solved, bool finished = true) {
  JobResult r;
  r.finished = finished;
  r.solved = solved;
  r.stats = stats(k);
  if (solved) r.solution = {static_cast<Token>(k)};
  return r;
}

TEST(Merge, NoSolutionCountsTheCoordinatorAndEveryJob) {
  const MergedPhase m = merge_phase(
      three_jobs(), {result(1, false), result(2, false), result(3, false)}, stats(100), false);
  EXPECT_FALSE(m.solved);
  EXPECT_EQ(m.job, kNoJob);
  EXPECT_EQ(m.stats, stats(106));
}

TEST(Merge, TheCoordinatorsOwnSolutionCountsWhenNoJobSolved) {
  const MergedPhase m = merge_phase(
      three_jobs(), {result(1, false), result(2, false), result(3, false)}, stats(100), true);
  EXPECT_TRUE(m.solved);
  EXPECT_EQ(m.job, kNoJob);
  EXPECT_EQ(m.stats, stats(106));
}

// Job 1 solved: the counters stop at its solution (its `before` and the jobs up to it); job 2,
// cancelled or finished, solved or not, and the coordinator's own end count nothing.
TEST(Merge, TheFirstSolvingJobCancelsTheLaterOnes) {
  for (const JobResult& later :
       {result(3, false), result(3, true), result(7, false, false), JobResult{}}) {
    const MergedPhase m =
        merge_phase(three_jobs(), {result(1, false), result(2, true), later}, stats(100), true);
    EXPECT_TRUE(m.solved);
    EXPECT_EQ(m.job, 1u);
    EXPECT_EQ(m.stats, stats(20 + 1 + 2));
  }
}

// Results arrive in any order (a backend stores them by job index): the earliest solution in the
// sequential order wins, whichever finished first.
TEST(Merge, ResultsOutOfOrderGiveTheSequentialOutcome) {
  std::vector<JobResult> results(3);
  for (size_t i : {2u, 0u, 1u}) results[i] = result(i + 1, i >= 1);
  const MergedPhase m = merge_phase(three_jobs(), results, stats(100), false);
  EXPECT_EQ(m.job, 1u);
  EXPECT_EQ(m.stats, stats(20 + 1 + 2));
}

TEST(Merge, AJobBeforeTheSolutionMustHaveFinished) {
  EXPECT_THROW(merge_phase(three_jobs(), {result(1, false, false), result(2, true), JobResult{}},
                           stats(100), false),
               Error);
  EXPECT_THROW(merge_phase(three_jobs(), {result(1, false), result(2, false), JobResult{}},
                           stats(100), false),
               Error);
}

TEST(Merge, NoJobsIsTheCoordinatorsOwnSearch) {
  const MergedPhase m = merge_phase({}, {}, stats(5), false);
  EXPECT_FALSE(m.solved);
  EXPECT_EQ(m.stats, stats(5));
}

TEST(Merge, OnlyJobsUpToTheFirstSolutionAreNeeded) {
  EXPECT_TRUE(job_needed(0, kNoJob));
  EXPECT_TRUE(job_needed(1000, kNoJob));
  EXPECT_TRUE(job_needed(3, 3));
  EXPECT_TRUE(job_needed(2, 3));
  EXPECT_FALSE(job_needed(4, 3));
}

}  // namespace
}  // namespace oops
