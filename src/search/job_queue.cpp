#include "search/job_queue.hpp"

#include <algorithm>
#include <cstdlib>
#include <iterator>
#include <utility>

namespace oops {

namespace {

bool env_is(const char* name, const char* value) {
  const char* v = std::getenv(name);
  return v && std::string(v) == value;
}

}  // namespace

bool stress_parts() {
  static const bool on = env_is("OOPS_STRESS_PARTS", "1");
  return on;
}

bool parts_disabled() {
  static const bool on = env_is("OOPS_PARTS", "0");
  return on;
}

void JobQueue::push(Job job, size_t key) {
  {
    std::lock_guard<std::mutex> lk(mu_);
    jobs_.push_back(std::move(job));
    keys_.push_back(key);
    results_.emplace_back();
    add_untaken_locked();
    requests_ = 0;
    if (virtual_) release_locked(jobs_.size() - 1);
    update_want_locked();
  }
  work_cv_.notify_one();
}

void JobQueue::push_part(Job part, size_t key) {
  {
    std::lock_guard<std::mutex> lk(mu_);
    if (requests_ > 0) --requests_;
    if (remote_) {
      parts_out_.emplace_back(key, std::move(part));
    } else {
      jobs_.push_back(std::move(part));
      keys_.push_back(key);
      results_.emplace_back();
      add_untaken_locked();
      if (virtual_) release_locked(jobs_.size() - 1);
    }
    update_want_locked();
  }
  if (remote_)
    done_cv_.notify_all();
  else
    work_cv_.notify_one();
}

void JobQueue::add_untaken_locked() {
  untaken_.insert({keys_.back(), jobs_.size() - 1});
  untaken_changed_locked();
}

void JobQueue::untaken_changed_locked() {
  first_untaken_.store(untaken_.empty() ? kNoJob : untaken_.begin()->first,
                       std::memory_order_relaxed);
  update_want_locked();
}

void JobQueue::take_first_locked(Taken& t) {
  const size_t index = untaken_.begin()->second;
  untaken_.erase(untaken_.begin());
  t = {index, keys_[index], &jobs_[index]};
  untaken_changed_locked();
}

bool JobQueue::long_job_gives_part(size_t key, Time units) const {
  if (always_want_) return false;  // it gives one at every poll anyway
  const size_t first = first_untaken_.load(std::memory_order_relaxed);
  if (first == kNoJob || first <= key) return false;  // no later job waits
  const uint64_t jobs = delivered_jobs_.load(std::memory_order_relaxed);
  if (jobs < kLongJobMinDelivered) return false;
  const double mean = static_cast<double>(delivered_units_.load(std::memory_order_relaxed)) /
                      static_cast<double>(jobs);
  return static_cast<double>(units) > kLongJobFactor * mean;
}

bool JobQueue::give_back_last(size_t& key) {
  std::lock_guard<std::mutex> lk(mu_);
  if (untaken_.empty() || stop_) return false;
  const auto last = std::prev(untaken_.end());
  key = last->first;
  untaken_.erase(last);
  ++finished_;  // not in newly_delivered(): rank 0 has it back
  untaken_changed_locked();
  return true;
}

void JobQueue::untake(size_t index) {
  {
    std::lock_guard<std::mutex> lk(mu_);
    untaken_.insert({keys_[index], index});
    untaken_changed_locked();
  }
  work_cv_.notify_one();
}

void JobQueue::request_part() {
  std::lock_guard<std::mutex> lk(mu_);
  ++requests_;
  update_want_locked();
}

void JobQueue::clear_requests() {
  std::lock_guard<std::mutex> lk(mu_);
  requests_ = 0;
  update_want_locked();
}

size_t JobQueue::requests() const {
  std::lock_guard<std::mutex> lk(mu_);
  return requests_;
}

size_t JobQueue::idle() const {
  std::lock_guard<std::mutex> lk(mu_);
  return idle_;
}

std::vector<std::pair<size_t, Job>> JobQueue::take_parts() {
  std::lock_guard<std::mutex> lk(mu_);
  return std::exchange(parts_out_, {});
}

void JobQueue::release_locked(size_t index) {
  released_at_.push_back(virtual_->clock(VirtualClocks::self()));
  if (idle_ids_.empty()) return;
  virtual_->unblock(*idle_ids_.begin(), released_at_[index]);
  idle_ids_.erase(idle_ids_.begin());
}

void JobQueue::wake_all_locked() {
  if (!virtual_) return;
  const Time now = virtual_->clock(VirtualClocks::self());
  for (size_t j : idle_ids_) virtual_->unblock(j, now);
  idle_ids_.clear();
  virtual_->unblock(0, now);  // the coordinator, if it waits for the results
}

bool JobQueue::take_virtual(Taken& t) {
  const size_t me = VirtualClocks::self();
  std::unique_lock<std::mutex> lk(mu_);
  for (;;) {
    if (!untaken_.empty() && !stop_) {
      take_first_locked(t);
      const Time at = released_at_[t.index];
      lk.unlock();
      virtual_->wait_until(me, at);
      return true;
    }
    if (no_more_work_locked()) {
      update_want_locked();
      return false;
    }
    idle_ids_.insert(me);
    ++idle_;
    update_want_locked();
    lk.unlock();
    virtual_->block(me);
    lk.lock();
    idle_ids_.erase(me);
    --idle_;
    update_want_locked();
  }
}

void JobQueue::update_want_locked() {
  // remote: rank 0 asks when threads wait elsewhere, whatever this rank holds ahead
  const bool wanted = remote_ ? requests_ > 0 : untaken_.empty() && (requests_ > 0 || idle_ > 0);
  want_.store(always_want_ || (!stop_ && wanted), std::memory_order_relaxed);
}

void JobQueue::close() {
  {
    std::lock_guard<std::mutex> lk(mu_);
    closed_ = true;
    if (no_more_work_locked()) wake_all_locked();
  }
  work_cv_.notify_all();
}

size_t JobQueue::untaken() const {
  std::lock_guard<std::mutex> lk(mu_);
  return untaken_.size();
}

bool JobQueue::take(Taken& t) {
  if (virtual_) return take_virtual(t);
  std::unique_lock<std::mutex> lk(mu_);
  if (untaken_.empty() && !no_more_work_locked()) {
    ++idle_;
    update_want_locked();
    work_cv_.wait(lk, [&] { return !untaken_.empty() || no_more_work_locked(); });
    --idle_;
  }
  if (untaken_.empty() || stop_) {
    update_want_locked();
    return false;
  }
  take_first_locked(t);
  return true;
}

bool JobQueue::try_take(Taken& t) {
  std::lock_guard<std::mutex> lk(mu_);
  if (untaken_.empty() || stop_) return false;
  take_first_locked(t);
  return true;
}

void JobQueue::deliver(size_t index, JobResult r) {
  bool last;
  {
    std::lock_guard<std::mutex> lk(mu_);
    const bool solved = r.finished && r.solved;
    if (r.finished) {
      delivered_units_.store(delivered_units_.load(std::memory_order_relaxed) + r.stats.time_units,
                             std::memory_order_relaxed);
      if (!is_part_key(keys_[index]))
        delivered_jobs_.store(delivered_jobs_.load(std::memory_order_relaxed) + 1,
                              std::memory_order_relaxed);
    }
    results_[index] = std::move(r);
    ++finished_;
    if (remote_) delivered_.push_back(index);
    if (solved) solved_at_locked(keys_[index]);
    last = no_more_work_locked();
    if (last) wake_all_locked();
  }
  done_cv_.notify_all();
  if (last) work_cv_.notify_all();  // the last result ends the waits of idle workers (take)
}

void JobQueue::solved_at(size_t key) {
  std::lock_guard<std::mutex> lk(mu_);
  solved_at_locked(key);
}

void JobQueue::solved_at_locked(size_t key) {
  if (key < first_solved_.load()) first_solved_.store(key);
}

void JobQueue::fail(const std::string& error) {
  {
    std::lock_guard<std::mutex> lk(mu_);
    if (error_.empty()) error_ = error;
  }
  stop();
}

void JobQueue::fail_out_of_memory() {
  {
    std::lock_guard<std::mutex> lk(mu_);
    out_of_memory_ = true;
  }
  stop();
}

void JobQueue::stop() {
  {
    std::lock_guard<std::mutex> lk(mu_);
    stop_ = true;
    update_want_locked();
    wake_all_locked();
  }
  done_cv_.notify_all();
  work_cv_.notify_all();
}

void JobQueue::wait_for_work(std::chrono::microseconds timeout) {
  std::unique_lock<std::mutex> lk(mu_);
  work_cv_.wait_for(lk, timeout, [&] { return !untaken_.empty() || no_more_work_locked(); });
}

void JobQueue::wait_for_results(std::chrono::microseconds timeout) {
  std::unique_lock<std::mutex> lk(mu_);
  done_cv_.wait_for(lk, timeout);
}

void JobQueue::wait_for_delivery(std::chrono::microseconds timeout) {
  std::unique_lock<std::mutex> lk(mu_);
  done_cv_.wait_for(lk, timeout,
                    [&] { return stop_ || !delivered_.empty() || !parts_out_.empty(); });
}

bool JobQueue::all_delivered() const {
  std::lock_guard<std::mutex> lk(mu_);
  return finished_ == jobs_.size();
}

bool JobQueue::drained() const {
  std::lock_guard<std::mutex> lk(mu_);
  return no_more_work_locked();
}

std::vector<size_t> JobQueue::newly_delivered() {
  std::lock_guard<std::mutex> lk(mu_);
  return std::exchange(delivered_, {});
}

SearchStats JobQueue::stats_so_far() const {
  std::lock_guard<std::mutex> lk(mu_);
  SearchStats s;
  for (const JobResult& r : results_) s = s + r.stats;
  return s;
}

std::string JobQueue::error() const {
  std::lock_guard<std::mutex> lk(mu_);
  return error_;
}

bool JobQueue::out_of_memory() const {
  std::lock_guard<std::mutex> lk(mu_);
  return out_of_memory_;
}

size_t JobQueue::key(size_t index) const {
  std::lock_guard<std::mutex> lk(mu_);
  return keys_[index];
}

JobQueue::InOrder JobQueue::take_in_order() {
  std::lock_guard<std::mutex> lk(mu_);
  std::vector<size_t> order(jobs_.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return keys_[a] < keys_[b]; });
  InOrder o;
  o.jobs.reserve(order.size());
  o.results.reserve(order.size());
  o.keys.reserve(order.size());
  for (size_t i : order) {
    o.jobs.push_back(std::move(jobs_[i]));
    o.results.push_back(std::move(results_[i]));
    o.keys.push_back(keys_[i]);
  }
  return o;
}

}  // namespace oops
