// The merge of a split phase (docs/search.md, "Phase backends"): which job's result counts, and the
// sequential search's counters. Pure functions of plain data, the same for every backend.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "search/job.hpp"
#include "search/stats.hpp"

namespace oops {

inline constexpr size_t kNoJob = SIZE_MAX;

// Whether job `index` can still matter once job `first_solved` (kNoJob: none yet) has found a
// solution: only jobs before it in the sequential order can; later ones may be cancelled.
inline bool job_needed(size_t index, size_t first_solved) { return index <= first_solved; }

// The outcome of a split phase as the sequential search has it.
struct MergedPhase {
  bool solved = false;
  size_t job = kNoJob;  // the job whose solution is the phase's (kNoJob: the coordinator's own)
  SearchStats stats;    // the counters at the end of the phase (the solution's, if solved)
};

// Jobs are handed out in the sequential (depth-first) order; results[i] is job i's. The first job
// that solved is the sequential search's solution, and its counters are its `before` plus the
// jobs up to it; without one the phase's are the coordinator's own (`own`, which include what it
// searched itself and its solution `own_solved`, if any) plus every job's. Every job up to the
// solution (or every job, without one) must have finished; the results after it may be anything.
MergedPhase merge_phase(const std::vector<Job>& jobs, const std::vector<JobResult>& results,
                        const SearchStats& own, bool own_solved);

}  // namespace oops
