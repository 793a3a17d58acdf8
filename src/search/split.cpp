#include "search/split.hpp"

#include <chrono>
#include <cstdint>
#include <utility>

namespace oops {

namespace {

using Clock = std::chrono::steady_clock;

// The coordinator's hooks: it searches the children of every prefix above the split itself, in
// Try's order; a small child joins its parent's batch, handed out as one job before the next big
// subtree (searched here) and at the end of the children. Job i's `before` is the coordinator's
// counters when it handed the job out, so the sequential search's counters at the end of job i are
// before_i + the sum of jobs 0..i (merge_phase).
class Coordinator final : public SearchHooks {
 public:
  // releases (if not null): for each job, the coordinator's busy wall seconds since `start` when
  // it handed the job out (the job log)
  Coordinator(JobQueue& q, double split, TryMonitor& monitor, uint64_t& jobs_handed_out,
              std::vector<double>* releases, Clock::time_point start)
      : q_(q),
        split_(split),
        monitor_(monitor),
        jobs_handed_out_(jobs_handed_out),
        releases_(releases),
        start_(start) {}
  // Seconds spent waiting for the executors (the lead is bounded).
  double waited_s() const { return waited_s_; }

  size_t depth() const override { return SIZE_MAX; }

  bool children(Try& t, const Node& node) override {
    std::vector<Child> children;
    t.children(node, 1, children);
    std::vector<Token> batch;
    bool done = false;
    for (const Child& c : children) {
      if (done || !t.searching(node.depth)) break;
      if (c.p <= split_) {
        batch.push_back(c.z);
        continue;
      }
      if (!batch.empty()) {
        const Says says = hand_out(t, node.qp, batch);
        batch.clear();
        if (says != Says::GO_ON) {
          heed(t, says);
          continue;
        }
      }
      done = t.search_child(node, c.z, c.p);
    }
    if (!batch.empty() && !done && t.searching(node.depth)) heed(t, hand_out(t, node.qp, batch));
    return done;
  }

 private:
  enum class Says {
    GO_ON,  // the job is queued (or the phase stops on its own)
    CUT,    // a job found a solution: no later subtree can matter
    STOP,   // the search was asked to stop
  };
  static void heed(Try& t, Says says) {
    if (says == Says::CUT) t.cut_above(SIZE_MAX);
    if (says == Says::STOP) t.set_stopped(true);
  }

  Says hand_out(const Try& t, Addr qp, const std::vector<Token>& batch) {
    if (VirtualClocks* v = q_.virtual_clocks()) {
      v->report(0, t.stats().time_units);  // the job is released at the coordinator's clock
      if (monitor_.should_stop()) {
        q_.stop();
        return Says::STOP;
      }
    } else if (q_.untaken() >= kJobsAhead) {
      const Clock::time_point wait_start = Clock::now();
      while (q_.untaken() >= kJobsAhead && !q_.stopping() && q_.first_solved() == kNoJob) {
        q_.wait_for_results(std::chrono::milliseconds(50));
        if (monitor_.should_stop()) {
          q_.stop();
          return Says::STOP;
        }
      }
      waited_s_ += seconds_since(wait_start);
    }
    if (q_.first_solved() != kNoJob) return Says::CUT;  // no later job can matter
    if (q_.stopping()) return Says::GO_ON;
    const std::vector<Token>& code = t.model().code;
    const size_t index = jobs_handed_out_in_phase_++;
    if (index >> (64 - kJobKeyBits) != 0)
      throw Error("parallel search: more than 2^" + std::to_string(64 - kJobKeyBits) +
                  " jobs in a half phase (a larger split fraction)");
    const size_t key = index << kJobKeyBits;
    if (releases_) releases_->push_back(seconds_since(start_) - waited_s_);
    q_.push({std::vector<Token>(code.begin() + q_.setup().root + 1, code.begin() + qp + 1), batch,
             0, key + (size_t{1} << kJobKeyBits), t.stats()},
            key);
    ++jobs_handed_out_;
    return Says::GO_ON;
  }

  JobQueue& q_;
  double split_;
  TryMonitor& monitor_;
  uint64_t& jobs_handed_out_;
  std::vector<double>* releases_;
  Clock::time_point start_;
  double waited_s_ = 0;
  size_t jobs_handed_out_in_phase_ = 0;  // the next job's index (key: index << kJobKeyBits)
};

// Takes a job's solution of the half `h` on `root` as if it had found it there.
void take_solution(Try& root, const HalfPhase& h, const JobResult& r) {
  for (size_t i = 0; i < r.solution.size(); ++i)
    root.model().set_code(h.root + 1 + static_cast<Addr>(i), r.solution[i]);
  root.model().a_frozen = h.root + static_cast<Addr>(r.solution.size());
  for (size_t k : h.ring) root.solved_results()[k] = r.results[k];
}

}  // namespace

bool search_split(Try& root, const HalfPhase& h, TryMonitor& monitor, double split, JobQueue& q,
                  const std::function<Executors(JobQueue&)>& start_executors, SplitCounts& counts,
                  const JobLog& log) {
  const Clock::time_point start = Clock::now();
  const SearchStats own_start = root.stats();
  std::vector<double> releases;
  double coordinator_wall_s = 0;
  const Executors executors = start_executors(q);
  const size_t executor_count = executors.count;

  // the top of the tree, here; the subtrees in the executors
  bool own = false;
  std::string error;
  try {
    Coordinator coordinator(q, split, monitor, counts.jobs_handed_out, log ? &releases : nullptr,
                            start);
    own = root.search(h.root, h.ring, h.first, 0, h.P, &coordinator);
    coordinator_wall_s = seconds_since(start) - coordinator.waited_s();
  } catch (const std::bad_alloc&) {
    q.fail_out_of_memory();  // the executors are stopped and joined below, then it is rethrown
  } catch (const std::exception& e) {
    error = e.what();
  }
  const SearchStats own_end = root.stats();
  VirtualClocks* const virtual_clocks = q.virtual_clocks();
  if (virtual_clocks) virtual_clocks->report(0, own_end.time_units);
  q.close();
  if (!error.empty() || root.stopped()) q.stop();
  // wait for the jobs, reporting progress meanwhile
  while (virtual_clocks && !q.all_delivered() && !q.stopping()) virtual_clocks->block(0);
  if (virtual_clocks) virtual_clocks->finish(0);  // the workers take their turns to end
  while (!q.all_delivered() && !q.stopping()) {
    q.wait_for_results(std::chrono::milliseconds(200));
    if (monitor.should_stop()) {
      root.set_stopped(true);
      q.stop();
    }
    if (!q.stopping()) monitor.progress(own_end + q.stats_so_far());
  }
  executors.join();
  if (q.out_of_memory()) throw std::bad_alloc();
  if (error.empty()) error = q.error();
  if (!error.empty()) throw Error(error);
  if (root.stopped()) return false;

  // merge: the sequential search's outcome and counters
  JobQueue::InOrder done = q.take_in_order();
  const std::vector<Job>& jobs = done.jobs;
  const std::vector<JobResult>& results = done.results;
  const MergedPhase merged = merge_phase(jobs, results, own_end, own);
  for (size_t key : done.keys)
    if (is_part_key(key)) ++counts.parts_given;
  if (log) {
    SplitPhaseLog l;
    l.T = root.T();
    l.root = h.root;
    l.P = h.P;
    l.split = split;
    l.executors = executor_count;
    l.solved = merged.solved;
    l.solved_job = merged.job;
    l.coordinator = own_end - own_start;
    l.coordinator_wall_s = coordinator_wall_s;
    l.wall_s = seconds_since(start);
    if (virtual_clocks) {
      l.simulated_span = virtual_clocks->latest();
      l.sequential_units = (merged.stats - own_start).time_units;
    }
    l.jobs.reserve(jobs.size());
    for (size_t i = 0; i < jobs.size(); ++i) {
      const JobResult& r = results[i];
      // a part is released with the job it came from
      l.jobs.push_back({r.stats.time_units, r.stats.instructions, r.stats.tests, r.wall_s,
                        (jobs[i].before - own_start).time_units,
                        releases[handed_out_job(done.keys[i])], r.finished,
                        is_part_key(done.keys[i])});
    }
    log(l);
  }
  root.stats() = merged.stats;
  if (merged.job == kNoJob) return merged.solved;
  ++counts.solutions_from_jobs;
  if (is_part_key(done.keys[merged.job])) ++counts.solutions_from_parts;
  take_solution(root, h, results[merged.job]);
  return true;
}

}  // namespace oops
