#include "search/merge.hpp"

#include "core/types.hpp"

namespace oops {

MergedPhase merge_phase(const std::vector<Job>& jobs, const std::vector<JobResult>& results,
                        const SearchStats& own, bool own_solved) {
  if (results.size() != jobs.size()) throw Error("parallel search: a result per job expected");
  size_t j = kNoJob;
  for (size_t i = 0; i < results.size() && j == kNoJob; ++i)
    if (results[i].finished && results[i].solved) j = i;
  MergedPhase m;
  m.stats = j == kNoJob ? own : jobs[j].before;
  for (size_t i = 0; i < results.size() && job_needed(i, j); ++i) {
    if (!results[i].finished)
      throw Error("parallel search: a job before the solution did not finish");
    m.stats = m.stats + results[i].stats;
  }
  m.job = j;
  m.solved = j != kNoJob || own_solved;
  return m;
}

}  // namespace oops
