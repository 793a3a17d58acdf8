// A worker's side of a split half phase (docs/search.md, "Phase backends"): a job searched on a
// Try through its hooks (JobWalk: the path replayed, then the job's children, the rest given away
// as parts while others wait), the loop that takes a queue's jobs, and the pool of worker Trys.
#pragma once

#include <memory>
#include <thread>
#include <vector>

#include "search/job.hpp"
#include "search/job_queue.hpp"
#include "search/try.hpp"

namespace oops {

// Where a running job's parts go: asked at Try's hook polls whether one is wanted (an executor
// waits for work, or the job runs long), and handed the part (the end of the job in the sequential
// order) to queue; false if it cannot be queued (the worker keeps it).
class PartTaker {
 public:
  virtual ~PartTaker() = default;
  virtual bool wants_part() = 0;
  virtual bool give_part(Job part) = 0;
};

// Searches `job` of the half phase `s` on `w` (which has adopted `s`): replays the job's path from
// the setup's root, then searches its batch (or, for a part, its parent's children after
// job.after). `monitor` cancels it; `parts`, if set, takes the parts it gives away.
JobResult run_job(Try& w, const PhaseSetup& s, const Job& job, TryMonitor* monitor = nullptr,
                  PartTaker* parts = nullptr);

// A worker: takes the queue's jobs, one after another, and runs them on `w` (which has adopted
// the queue's setup), until none will come. Failures go to the queue.
void run_jobs(Try& w, JobQueue& q);

// Worker Trys of one experiment, kept from phase to phase (with their tapes): for a split phase,
// each adopts the queue's setup and runs its jobs (run_jobs) in a thread of its own.
class WorkerPool {
 public:
  WorkerPool(const Experiment& x, int workers) : x_(x), n_(workers) {}
  // The threads (none for a pool of 0), to be joined once the queue is drained.
  std::vector<std::thread> start(JobQueue& q);
  void reset() { workers_.clear(); }
  int size() const { return n_; }

 private:
  const Experiment& x_;
  int n_;
  std::vector<std::unique_ptr<Try>> workers_;
};

}  // namespace oops
