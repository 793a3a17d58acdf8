// A split half phase (docs/search.md, "Phase backends"), the one mechanism of every backend that
// splits the search: the coordinator walks the top of the tree on the driver's Try as the
// sequential search would (its SearchHooks) and queues each subtree below a probability as a job,
// in depth-first order; executors take the jobs in that order (job_queue.hpp) and deliver their
// results; merge_phase gives the sequential search's outcome and counters. ThreadBackend's
// executors are worker threads (job_walk.hpp); MpiBackend's are those and a thread that sends jobs
// to the other ranks (mpi.cpp, rank_loads.hpp), where each rank's worker threads run them from a
// JobQueue of its own.
#pragma once

#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

#include "search/job.hpp"
#include "search/job_queue.hpp"
#include "search/job_walk.hpp"
#include "search/merge.hpp"
#include "search/rank_loads.hpp"
#include "search/try.hpp"
#include "search/virtual_clocks.hpp"

namespace oops {

// What a backend counts over its split phases (tests, and the MPI test's check that ranks > 0
// really searched).
struct SplitCounts {
  uint64_t jobs_handed_out = 0, solutions_from_jobs = 0;
  uint64_t parts_given = 0;  // the parts that running jobs gave away (JobWalk::give_part)
  uint64_t solutions_from_parts = 0;
};

// Searches the half phase `h` split: `q` (made from root.setup(h)) receives a job for every
// subtree whose probability is at most `split`; `start_executors` starts the threads that run
// them (it gets the queue; they must end once q.drained() and their jobs are delivered). Returns
// as root.search() on its own would (PhaseBackend::search), rethrowing an executor's failure.
// `log`, if set, is given what the half phase cost, job by job, once it is merged.
bool search_split(Try& root, const HalfPhase& h, TryMonitor& monitor, double split, JobQueue& q,
                  const std::function<Executors(JobQueue&)>& start_executors, SplitCounts& counts,
                  const JobLog& log);

}  // namespace oops
