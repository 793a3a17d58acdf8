// A worker's side of a split half phase (docs/search.md, "Phase backends"): a job searched on a
// Try through its hooks (JobWalk: the path replayed, then the job's children, the rest given away
// as parts while others wait), the loop that takes a queue's jobs, and the pool of worker Trys.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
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

// The executors of one split half phase: how many, and the wait for all of them to end (once the
// queue is drained and their jobs are delivered).
struct Executors {
  size_t count = 0;
  std::function<void()> join;
};

// Worker Trys of one experiment, each with a thread of its own, kept for the whole run (with
// their tapes): the threads are started by the first split phase and then wait for the next.
// For a split phase each worker adopts the queue's setup and runs its jobs (run_jobs).
class WorkerPool {
 public:
  WorkerPool(const Experiment& x, int workers) : x_(x), n_(workers) {}
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;
  // Every worker runs q's jobs (none for a pool of 0); join() waits until each has ended.
  Executors start(JobQueue& q);
  // Drops the workers' Trys and tapes (a restored search has other tasks); only between phases.
  void reset();
  int size() const { return n_; }

 private:
  void serve(size_t i);  // worker i's thread

  const Experiment& x_;
  int n_;
  std::vector<std::unique_ptr<Try>> workers_;
  std::vector<std::thread> threads_;
  std::mutex mu_;
  std::condition_variable round_cv_, done_cv_;
  JobQueue* queue_ = nullptr;  // the current phase's
  uint64_t round_ = 0;         // split phases started
  size_t running_ = 0;         // workers still running the current phase's jobs
  bool quit_ = false;
};

}  // namespace oops
