// The jobs of one split half phase, their keys in the sequential order and their results: what
// the coordinator pushes, executors take and deliver, and the merge reads (docs/search.md, "Phase
// backends").
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "search/job.hpp"
#include "search/merge.hpp"
#include "search/virtual_clocks.hpp"

namespace oops {

// A running job gives a part while later jobs are queued once it has searched this many times
// the mean job's units since it began or last gave one (JobQueue::long_job_gives_part), and the
// mean is taken once this many of the coordinator's jobs have finished.
inline constexpr double kLongJobFactor = 2.0;
inline constexpr uint64_t kLongJobMinDelivered = 16;

// OOPS_STRESS_PARTS=1 in the environment (tests, docs/cluster.md): every job gives a part at every
// other Try invocation, wanted or not, and the MPI sender asks a rank for a job back after every
// fourth it sends, so that a small run exercises every path of parts and returns.
bool stress_parts();
// OOPS_PARTS=0 in the environment (measurements): no job gives a part.
bool parts_disabled();

// Wall seconds since `t` (job logs, never merged).
inline double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// The jobs of one split half phase and their results. A job's key is its place in the sequential
// order (job.hpp): the coordinator's job i has the key i << kJobKeyBits, and the parts that
// running jobs give away (JobWalk::give_part) take keys in between. A remote rank's queue holds the
// jobs sent to it with the same keys, so that "an earlier job solved" means the same on every rank.
// Jobs are indexed in the order they came.
static_assert(sizeof(size_t) >= 8, "job keys take 64 bits");
class JobQueue {
 public:
  // remote: a rank > 0's queue. newly_delivered() lists the results delivered and take_parts()
  // the parts given away (its receiver sends both to rank 0), and its workers give parts when rank
  // 0 asks (request_part) or a long job runs before jobs queued here. Otherwise parts join this
  // queue, and a worker gives one whenever another waits for work or a long job runs before later
  // queued ones (long_job_gives_part).
  explicit JobQueue(PhaseSetup setup, bool remote = false)
      : setup_(std::move(setup)), remote_(remote) {}
  const PhaseSetup& setup() const { return setup_; }

  // The producer (the coordinator, or a rank's receiver): a job at the end, and the end of them
  // (the parts of running jobs may still come). A pushed job ends the requests for parts: the
  // producer has work again.
  void push(Job job, size_t key);
  void close();
  // How many jobs are queued and not taken yet (the coordinator keeps a bounded lead).
  size_t untaken() const;

  // Parts of running jobs. wants_part(): whether a worker should give one now (no job is queued,
  // and a worker here waits or a part was asked for; remote: a part was asked for);
  // push_part(): one given (it joins the queue, or, remote, waits in take_parts() for the
  // receiver); request_part(): rank 0's ask for one (each part given meets one).
  bool wants_part() const { return want_.load(std::memory_order_relaxed); }
  void push_part(Job part, size_t key);
  void request_part();
  void clear_requests();
  size_t requests() const;
  size_t idle() const;  // the workers waiting in take()
  // Whether the job `key`, which has searched `units` since it began or last gave a part, should
  // give one now although no worker waits: it is long (over kLongJobFactor times the mean of the
  // coordinator's jobs so far, parts included) and a later job waits in the queue, which a part
  // of it would go before. In a phase that solves, only the jobs before the solver count, so the
  // earlier ones are split rather than left to run alone behind later ones. On a rank > 0 the
  // later job is one of its lead, and the part goes to rank 0, which queues it before its own.
  bool long_job_gives_part(size_t key, Time units) const;
  std::vector<std::pair<size_t, Job>> take_parts();
  // Queued jobs that go elsewhere (the MPI backend, when threads wait on another rank): a rank >
  // 0 gives back the untaken job with the largest key (true, its key in `key`), which then counts
  // as delivered here without a result; rank 0 queues a job given back as untaken again.
  bool give_back_last(size_t& key);
  void untake(size_t index);
  // Simulated workers (VirtualClocks): the executors take turns by their clocks, a job is
  // released at its giver's clock, and the coordinator keeps no bounded lead.
  void set_virtual(VirtualClocks* clocks) { virtual_ = clocks; }
  VirtualClocks* virtual_clocks() const { return virtual_; }
  // For tests: every poll of every job gives a part, wanted or not.
  void want_parts_always() {
    always_want_ = true;
    want_.store(true);
  }

  // Executors. take() gives the untaken job with the least key (a part of a job goes before the
  // later jobs) and blocks until a job is there (true) or none will come (false: closed and
  // every job delivered, so that no running job can give a part any more; or stopped);
  // try_take() does not block. `job` stays valid while more are pushed.
  struct Taken {
    size_t index = 0, key = 0;
    const Job* job = nullptr;
  };
  bool take(Taken& t);
  bool try_take(Taken& t);
  // The result of job `index` (default-constructed, unfinished, for one cancelled before it ran).
  void deliver(size_t index, JobResult r);
  // An executor's failure: the phase stops, and the coordinator rethrows it.
  void fail(const std::string& error);
  void fail_out_of_memory();

  // Whether job `key` can no longer matter: the phase stops, or an earlier job solved it.
  bool cancelled(size_t key) const {
    return stop_.load(std::memory_order_relaxed) ||
           !job_needed(key, first_solved_.load(std::memory_order_relaxed));
  }
  void stop();
  bool stopping() const { return stop_.load(); }
  const std::atomic<bool>& stop_flag() const { return stop_; }
  // A solution in job `key` found elsewhere (another rank): later jobs are cut.
  void solved_at(size_t key);
  size_t first_solved() const { return first_solved_.load(); }

  // Waits (at most `timeout`): for a job to take, the end of the jobs or a stop (a sender to
  // other ranks); for a result (the coordinator); for a delivery, a part or a stop (a remote
  // rank's receiver).
  void wait_for_work(std::chrono::microseconds timeout);
  void wait_for_results(std::chrono::microseconds timeout);
  void wait_for_delivery(std::chrono::microseconds timeout);
  // Whether every job pushed has a result (jobs skipped or cancelled included).
  bool all_delivered() const;
  // Whether no job will be taken any more (closed and every job delivered, or stopped).
  bool drained() const;
  // The jobs delivered since the last call, by index, in the order delivered (a receiver sends
  // their results back).
  std::vector<size_t> newly_delivered();
  // The counters of the results so far (progress).
  SearchStats stats_so_far() const;
  // The failure an executor reported ("" if none), and whether it ran out of memory.
  std::string error() const;
  bool out_of_memory() const;

  // After all executors ended: the jobs, their results and keys, moved out in the sequential
  // order (by key).
  struct InOrder {
    std::vector<Job> jobs;
    std::vector<JobResult> results;
    std::vector<size_t> keys;
  };
  InOrder take_in_order();
  JobResult& result(size_t index) { return results_[index]; }
  size_t key(size_t index) const;

 private:
  void solved_at_locked(size_t key);
  bool no_more_work_locked() const { return stop_ || (closed_ && finished_ == jobs_.size()); }
  void update_want_locked();
  void add_untaken_locked();      // the job pushed last joins the untaken ones
  void untaken_changed_locked();  // first_untaken_ and wants_part() follow untaken_
  void take_first_locked(Taken& t);
  bool take_virtual(Taken& t);
  void release_locked(size_t index);  // virtual: job `index` is there, an idle executor runs
  void wake_all_locked();             // virtual: no more work, or a stop: every waiter runs

  PhaseSetup setup_;
  bool remote_;
  mutable std::mutex mu_;
  std::condition_variable work_cv_, done_cv_;
  std::deque<Job> jobs_;  // a deque: a reference to a job stays valid while more come
  std::deque<size_t> keys_;
  std::deque<JobResult> results_;
  std::vector<size_t> delivered_;  // delivered since the last newly_delivered() (if remote)
  std::vector<std::pair<size_t, Job>> parts_out_;  // given away, for the receiver (if remote)
  std::set<std::pair<size_t, size_t>> untaken_;    // (key, index) of the jobs not taken yet
  std::atomic<size_t> first_untaken_{kNoJob};      // the least key in untaken_
  std::atomic<Time> delivered_units_{0};           // the units of the finished results
  std::atomic<uint64_t> delivered_jobs_{0};        // the coordinator's jobs among them
  size_t finished_ = 0;                            // jobs with a result
  size_t idle_ = 0;                                // executors waiting in take()
  size_t requests_ = 0;                            // parts asked for and not given yet
  std::atomic<bool> want_{false};                  // wants_part()
  bool always_want_ = false;
  VirtualClocks* virtual_ = nullptr;
  std::deque<Time> released_at_;  // virtual: each job's giver's clock
  std::set<size_t> idle_ids_;     // virtual: the executors waiting for a job
  bool closed_ = false;
  std::atomic<size_t> first_solved_{kNoJob};
  std::atomic<bool> stop_{false};
  std::string error_;
  bool out_of_memory_ = false;
};

}  // namespace oops
