#include "search/job_walk.hpp"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <utility>

#include "core/types.hpp"

namespace oops {

namespace {

// A worker's monitor for one job: stop when the phase stops or an earlier job solved it; give
// the rest of the job away while the queue wants parts, each part taking the upper half of the
// job's keys that are left (job.hpp).
class JobMonitor final : public TryMonitor, public PartTaker {
 public:
  JobMonitor(JobQueue& q, size_t key, const Job& job, const Try& w)
      : q_(q),
        key_(key),
        end_(job.end),
        before_(job.before),
        w_(w),
        since_part_(w.stats().time_units) {}
  bool should_stop() override {
    if (VirtualClocks* v = q_.virtual_clocks())
      v->report(VirtualClocks::self(), w_.stats().time_units);
    return q_.cancelled(key_);
  }
  const std::atomic<bool>* stop_flag() const override { return &q_.stop_flag(); }
  bool wants_part() override {
    return !parts_disabled() &&
           (q_.wants_part() || q_.long_job_gives_part(key_, w_.stats().time_units - since_part_));
  }
  bool give_part(Job part) override {
    if (end_ - key_ < 2) return false;  // no key left between this job and its last part
    const size_t key = key_ + (end_ - key_) / 2;
    part.end = end_;
    part.before = before_;
    end_ = key;
    since_part_ = w_.stats().time_units;
    q_.push_part(std::move(part), key);
    return true;
  }

 private:
  JobQueue& q_;
  size_t key_, end_;
  SearchStats before_;
  const Try& w_;
  Time since_part_;  // the worker's units when the job began or last gave a part
};

// A worker's hooks for one job (run_job): at the Try depths of the job's path, the path's next
// token, priced as the coordinator did; at its parent, the job's batch, or, for a part given away,
// the parent's children after job.after, listed where the state that prices them is live and then
// searched as a batch, so that it can give the later half of them away in turn. Every few hundred
// Try invocations it gives the rest of itself away if the queue wants a part (give_part). The
// job's counters are those from its parent on.
class JobWalk final : public SearchHooks {
 public:
  JobWalk(const Job& job, Addr root, PartTaker* parts) : job_(job), root_(root), parts_(parts) {}
  size_t depth() const override { return job_.path.size(); }
  bool parent_reached() const { return parent_reached_; }
  const SearchStats& at_parent() const { return at_parent_; }

  bool children(Try& t, const Node& node) override {
    const size_t depth = node.depth;
    if (depth == job_.path.size()) at_parent_ = t.stats(), parent_reached_ = true;
    if (!node.requester) {
      if (!t.stopped()) throw Error("parallel search: a job's replay did not reach its request");
      return false;
    }
    if (depth < job_.path.size()) {
      const Token z = job_.path[depth];
      return t.search_child(node, z, Try::child_p(node, z));
    }
    if (!job_.batch.empty()) {
      batch_ = job_.batch;
    } else {
      listed_.clear();
      t.children(node, job_.after + 1, listed_);
      batch_.clear();
      for (const Child& c : listed_) batch_.push_back(c.z);
    }
    bool done = false;
    batch_end_ = batch_.size();
    for (batch_pos_ = 0; batch_pos_ < batch_end_ && !done && t.searching(depth); ++batch_pos_) {
      const Token z = batch_[batch_pos_];
      done = t.search_child(node, z, Try::child_p(node, z));
    }
    return done;
  }

  void poll(Try& t, size_t depth) override {
    if (parts_ && parts_->wants_part()) give_part(t, depth);
  }

 private:
  // At Try depth `depth` of the job: gives the children that follow the current one at the
  // shallowest depth of the job that may have some, and ends its own search of that depth (and
  // every shallower one) after the current child.
  void give_part(Try& t, size_t depth) {
    // The depths above the job's parent are its path; those above the cut have given theirs.
    for (size_t d = std::max(job_.path.size(), t.cut_depth()); d < depth; ++d) {
      Job part;
      if (d == job_.path.size()) {
        // the batch's children are known (a part's were listed when its replay reached them):
        // the later half of those left goes, so that a batch is halved again and again rather
        // than peeled a child at a time
        const size_t left = batch_end_ - (batch_pos_ + 1);
        if (left == 0) continue;  // the batch's last child: none follow here
        const size_t from = batch_pos_ + 1 + left / 2;
        part.path = job_.path;
        part.batch.assign(batch_.begin() + static_cast<std::ptrdiff_t>(from),
                          batch_.begin() + static_cast<std::ptrdiff_t>(batch_end_));
        if (parts_->give_part(std::move(part))) batch_end_ = from;
        return;
      }
      // children after the current one may or may not exist; a part without any costs its replay
      const std::vector<Token>& code = t.model().code;
      const auto path_begin = code.begin() + root_ + 1;
      part.path.assign(path_begin, path_begin + static_cast<std::ptrdiff_t>(d));
      part.after = code[static_cast<size_t>(root_) + d + 1];
      if (parts_->give_part(std::move(part))) t.cut_above(d + 1);
      return;
    }
  }

  const Job& job_;
  Addr root_;
  PartTaker* parts_;
  SearchStats at_parent_;  // the counters when the replay reached the job's parent
  bool parent_reached_ = false;
  std::vector<Token> batch_;  // the job's batch, or the children a part's parent listed
  std::vector<Child> listed_;
  size_t batch_pos_ = 0, batch_end_ = 0;  // the batch's child searched now; the end of those kept
};

}  // namespace

JobResult run_job(Try& w, const PhaseSetup& s, const Job& job, TryMonitor* monitor,
                  PartTaker* parts) {
  JobWalk walk(job, s.root, parts);
  w.set_stopped(false);
  w.set_monitor(monitor);
  const Addr frozen = w.model().a_frozen;
  bool done = false;
  try {
    done = w.search(s.root, s.ring, s.first, 0, s.P, &walk);
  } catch (...) {
    w.set_monitor(nullptr);
    throw;
  }
  JobResult r;
  r.finished = !w.stopped();
  // what the job's children counted: nothing is counted after them on the way back up the path
  if (walk.parent_reached()) r.stats = w.stats() - walk.at_parent();
  if (done) {
    r.solved = true;
    const std::vector<Token>& code = w.model().code;
    r.solution.assign(code.begin() + s.root + 1, code.begin() + w.model().a_frozen + 1);
    r.results = w.solved_results();
    w.model().a_frozen = frozen;
    w.solved_results().assign(w.tasks().size(), nlohmann::json());
  }
  w.set_monitor(nullptr);
  w.set_stopped(false);
  return r;
}

void run_jobs(Try& w, JobQueue& q) {
  JobQueue::Taken t;
  while (q.take(t)) {
    if (q.cancelled(t.key)) {
      q.deliver(t.index, {});
      continue;
    }
    try {
      JobMonitor monitor(q, t.key, *t.job, w);
      const auto start = std::chrono::steady_clock::now();
      JobResult r = run_job(w, q.setup(), *t.job, &monitor, &monitor);
      r.wall_s = seconds_since(start);
      // virtual: the result is delivered at the end of the job's work
      if (VirtualClocks* v = q.virtual_clocks())
        v->report(VirtualClocks::self(), w.stats().time_units);
      q.deliver(t.index, std::move(r));
    } catch (const std::bad_alloc&) {
      // rethrown as it is by the driver, for the caller to name (the run says what to do)
      q.fail_out_of_memory();
      q.deliver(t.index, {});
    } catch (const std::exception& e) {
      q.fail(e.what());
      q.deliver(t.index, {});
    }
  }
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lk(mu_);
    quit_ = true;
  }
  round_cv_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void WorkerPool::reset() {
  std::lock_guard<std::mutex> lk(mu_);
  workers_.clear();  // made again by the next start()
}

Executors WorkerPool::start(JobQueue& q) {
  while (workers_.size() < static_cast<size_t>(n_)) workers_.push_back(std::make_unique<Try>(x_));
  for (auto& w : workers_) {
    if (stress_parts()) w->set_poll_every_power(1);
    w->adopt(q.setup());
  }
  if (stress_parts()) q.want_parts_always();
  {
    std::lock_guard<std::mutex> lk(mu_);
    queue_ = &q;
    running_ = workers_.size();
    ++round_;
  }
  while (threads_.size() < workers_.size())
    threads_.emplace_back([this, i = threads_.size()] { serve(i); });
  round_cv_.notify_all();
  return {workers_.size(), [this] {
            std::unique_lock<std::mutex> lk(mu_);
            done_cv_.wait(lk, [&] { return running_ == 0; });
          }};
}

void WorkerPool::serve(size_t i) {
  uint64_t seen = 0;
  for (;;) {
    JobQueue* q = nullptr;
    Try* w = nullptr;
    {
      std::unique_lock<std::mutex> lk(mu_);
      round_cv_.wait(lk, [&] { return quit_ || round_ != seen; });
      if (quit_) return;
      seen = round_;
      q = queue_;
      w = workers_[i].get();
    }
    VirtualClocks* v = q->virtual_clocks();
    if (v) {
      VirtualClocks::set_self(i + 1);
      v->start(i + 1, w->stats().time_units);
    }
    run_jobs(*w, *q);
    if (v) v->finish(i + 1);
    {
      std::lock_guard<std::mutex> lk(mu_);
      if (--running_ == 0) done_cv_.notify_all();
    }
  }
}

}  // namespace oops
