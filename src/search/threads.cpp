#include "search/threads.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <string>
#include <thread>

#include "search/merge.hpp"

namespace oops {

namespace {

// how many jobs the coordinator may hand out ahead of the workers
constexpr size_t kJobsAhead = 256;

// One split half phase. The coordinator walks the top of the search tree as the sequential search
// would and hands each subtree whose probability is at most `split` to a job, in depth-first
// order; workers take jobs in that order. Job i's counters are those of its subtrees, its `before`
// the coordinator's counters when it handed the job out, so the sequential search's counters at
// the end of job i are before_i + the sum of jobs 0..i (merge_phase). The first job (in order)
// that finds a solution is the sequential search's solution; later jobs are cancelled.
struct Shared {
  PhaseSetup setup;
  double split = 0;
  std::mutex mu;
  std::condition_variable work_cv, done_cv;
  std::deque<Job> jobs;  // a deque: a worker's reference to a job stays valid while more come
  std::deque<JobResult> results;
  size_t next = 0;       // the next job a worker takes
  size_t finished = 0;   // jobs with a result
  bool emitting = true;  // the coordinator may still hand out jobs
  std::atomic<size_t> first_solved{kNoJob};
  std::atomic<bool> stop{false};
  std::string error;           // a worker's exception, rethrown by the coordinator
  bool out_of_memory = false;  // a worker's std::bad_alloc, rethrown as it is

  bool cancelled(size_t index) const {
    return stop.load(std::memory_order_relaxed) ||
           !job_needed(index, first_solved.load(std::memory_order_relaxed));
  }
};

// A worker's monitor for one job: stop when the phase stops or an earlier job solved it.
class JobMonitor final : public TryMonitor {
 public:
  JobMonitor(const Shared& sh, size_t index) : sh_(sh), index_(index) {}
  bool should_stop() override { return sh_.cancelled(index_); }

 private:
  const Shared& sh_;
  size_t index_;
};

// The coordinator's sink: a small child joins its parent's batch, handed out as one job before
// the next big subtree (searched here) and at the end of the children.
class Coordinator final : public SubtreeSink {
 public:
  Coordinator(Shared& sh, TryMonitor& monitor, uint64_t& jobs_handed_out)
      : sh_(sh), monitor_(monitor), jobs_handed_out_(jobs_handed_out) {}

  Says child(const Try& t, Addr qp, size_t depth, Token z, double pz) override {
    if (batches_.size() <= depth) batches_.resize(depth + 1);
    std::vector<Token>& batch = batches_[depth];
    if (pz <= sh_.split) {
      batch.push_back(z);
      return Says::TAKEN;
    }
    if (batch.empty()) return Says::SEARCH;
    const Says says = hand_out(t, qp, batch);
    batch.clear();
    return says;
  }

  Says end_children(const Try& t, Addr qp, size_t depth, bool more) override {
    if (depth >= batches_.size() || batches_[depth].empty()) return Says::SEARCH;
    const Says says = more ? hand_out(t, qp, batches_[depth]) : Says::SEARCH;
    batches_[depth].clear();
    return says;
  }

 private:
  Says hand_out(const Try& t, Addr qp, const std::vector<Token>& batch) {
    Says says = Says::SEARCH;
    std::unique_lock<std::mutex> lk(sh_.mu);
    while (sh_.jobs.size() - sh_.next >= kJobsAhead && !sh_.stop &&
           sh_.first_solved.load() == kNoJob) {
      sh_.done_cv.wait_for(lk, std::chrono::milliseconds(50));
      if (monitor_.should_stop()) {
        says = Says::STOP;
        sh_.stop = true;
      }
    }
    if (says == Says::STOP) return says;
    if (sh_.first_solved.load() != kNoJob) return Says::CUT;  // no later job can matter
    if (sh_.stop) return says;
    const std::vector<Token>& code = t.model().code;
    sh_.jobs.push_back(
        {std::vector<Token>(code.begin() + sh_.setup.root + 1, code.begin() + qp + 1), batch,
         t.stats()});
    ++jobs_handed_out_;
    sh_.results.emplace_back();
    lk.unlock();
    sh_.work_cv.notify_one();
    return says;
  }

  Shared& sh_;
  TryMonitor& monitor_;
  uint64_t& jobs_handed_out_;
  std::vector<std::vector<Token>> batches_;  // each depth's children for its next job
};

void work(Try& w, Shared& sh) {
  for (;;) {
    size_t i;
    const Job* job;  // stays valid while more are pushed (a deque), but is looked up under the lock
    {
      std::unique_lock<std::mutex> lk(sh.mu);
      sh.work_cv.wait(lk, [&] { return sh.next < sh.jobs.size() || !sh.emitting || sh.stop; });
      if (sh.next >= sh.jobs.size() || sh.stop) return;
      i = sh.next++;
      job = &sh.jobs[i];
    }
    if (sh.cancelled(i)) {
      std::lock_guard<std::mutex> lk(sh.mu);
      ++sh.finished;
      continue;
    }
    try {
      JobMonitor monitor(sh, i);
      JobResult r = w.run_job(sh.setup, *job, &monitor);
      const bool solved = r.solved;
      std::lock_guard<std::mutex> lk(sh.mu);
      sh.results[i] = std::move(r);
      ++sh.finished;
      if (solved && i < sh.first_solved.load()) sh.first_solved.store(i);
    } catch (const std::bad_alloc&) {
      // rethrown as it is by the driver, for the caller to name (the run says what to do)
      std::lock_guard<std::mutex> lk(sh.mu);
      sh.out_of_memory = true;
      sh.stop = true;
      ++sh.finished;
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lk(sh.mu);
      if (sh.error.empty()) sh.error = e.what();
      sh.stop = true;
      ++sh.finished;
    }
    sh.done_cv.notify_all();
  }
}

}  // namespace

ThreadBackend::ThreadBackend(const Experiment& x, int threads, double split_fraction,
                             double min_budget)
    : x_(x), threads_(threads), split_fraction_(split_fraction), min_budget_(min_budget) {}

ThreadBackend::~ThreadBackend() = default;

bool ThreadBackend::search(Try& root, const HalfPhase& h, TryMonitor& monitor) {
  if (threads_ <= 1 || h.P * static_cast<double>(root.T()) < min_budget_)
    return root.search(h.root, h.ring, h.first, 0, h.P);  // not worth the threads

  Shared sh;
  sh.setup = root.setup(h);
  sh.split = h.P * split_fraction_;
  while (workers_.size() < static_cast<size_t>(threads_))
    workers_.push_back(std::make_unique<Try>(x_));
  for (auto& w : workers_) w->adopt(sh.setup);
  std::vector<std::thread> threads;
  for (auto& w : workers_) threads.emplace_back([&w, &sh] { work(*w, sh); });

  // the top of the tree, here; the subtrees in the workers
  bool own = false;
  std::string error;
  bool out_of_memory = false;
  try {
    Coordinator coordinator(sh, monitor, jobs_handed_out_);
    own = root.search(h.root, h.ring, h.first, 0, h.P, &coordinator);
  } catch (const std::bad_alloc&) {
    out_of_memory = true;  // the workers are stopped and joined below, then it is rethrown
  } catch (const std::exception& e) {
    error = e.what();
  }
  const SearchStats own_end = root.stats();
  {
    std::unique_lock<std::mutex> lk(sh.mu);
    sh.emitting = false;
    sh.out_of_memory = sh.out_of_memory || out_of_memory;
    if (!error.empty() || root.stopped() || out_of_memory) sh.stop = true;
    sh.work_cv.notify_all();
    // wait for the jobs, reporting progress meanwhile
    while (sh.finished < sh.jobs.size() && !sh.stop) {
      sh.done_cv.wait_for(lk, std::chrono::milliseconds(200));
      if (monitor.should_stop()) {
        root.set_stopped(true);
        sh.stop = true;
      }
      if (!sh.stop) {
        SearchStats so_far = own_end;
        for (const JobResult& r : sh.results) so_far = so_far + r.stats;
        lk.unlock();
        monitor.progress(so_far);
        lk.lock();
      }
    }
  }
  sh.work_cv.notify_all();
  for (std::thread& th : threads) th.join();
  if (sh.out_of_memory) throw std::bad_alloc();
  if (error.empty()) error = sh.error;
  if (!error.empty()) throw Error(error);
  if (root.stopped()) return false;

  // merge: the sequential search's outcome and counters
  const std::vector<JobResult> results(std::make_move_iterator(sh.results.begin()),
                                       std::make_move_iterator(sh.results.end()));
  const MergedPhase merged = merge_phase(std::vector<Job>(std::make_move_iterator(sh.jobs.begin()),
                                                          std::make_move_iterator(sh.jobs.end())),
                                         results, own_end, own);
  root.stats() = merged.stats;
  if (merged.job == kNoJob) return merged.solved;
  ++solutions_from_jobs_;
  root.take_solution(h, results[merged.job]);
  return true;
}

}  // namespace oops
