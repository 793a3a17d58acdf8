#include "search/virtual_clocks.hpp"

namespace oops {

namespace {
thread_local size_t t_participant = 0;
}

VirtualClocks::VirtualClocks(size_t participants, Time slack) : slack_(slack), p_(participants) {
  for (size_t i = 0; i < participants; ++i)
    cv_.push_back(std::make_unique<std::condition_variable>());
}

void VirtualClocks::set_self(size_t i) { t_participant = i; }
size_t VirtualClocks::self() { return t_participant; }

void VirtualClocks::start(size_t i, Time units) {
  std::unique_lock<std::mutex> lk(mu_);
  p_[i].mark = units;
  wait_turn_locked(lk, i);
}

void VirtualClocks::report(size_t i, Time units) {
  std::unique_lock<std::mutex> lk(mu_);
  p_[i].clock += units - p_[i].mark;
  p_[i].mark = units;
  for (size_t j = 0; j < p_.size(); ++j)
    if (j != i && p_[j].runnable && !p_[j].done && p_[i].clock - slack_ > p_[j].clock) {
      pass_locked();
      wait_turn_locked(lk, i);
      return;
    }
}

void VirtualClocks::wait_until(size_t i, Time at) {
  std::unique_lock<std::mutex> lk(mu_);
  p_[i].clock = std::max(p_[i].clock, at);
  pass_locked();
  wait_turn_locked(lk, i);
}

void VirtualClocks::block(size_t i) {
  std::unique_lock<std::mutex> lk(mu_);
  p_[i].runnable = false;
  pass_locked();
  wait_turn_locked(lk, i);
}

void VirtualClocks::unblock(size_t j, Time at) {
  std::lock_guard<std::mutex> lk(mu_);
  if (p_[j].runnable || p_[j].done) return;
  p_[j].runnable = true;
  p_[j].clock = std::max(p_[j].clock, at);
}

void VirtualClocks::finish(size_t i) {
  std::lock_guard<std::mutex> lk(mu_);
  p_[i].done = true;
  p_[i].runnable = false;
  if (running_ == i) pass_locked();
}

Time VirtualClocks::clock(size_t i) const {
  std::lock_guard<std::mutex> lk(mu_);
  return p_[i].clock;
}

Time VirtualClocks::latest() const {
  std::lock_guard<std::mutex> lk(mu_);
  Time t = 0;
  for (const Participant& p : p_) t = std::max(t, p.clock);
  return t;
}

void VirtualClocks::pass_locked() {
  size_t best = SIZE_MAX;
  for (size_t j = 0; j < p_.size(); ++j)
    if (p_[j].runnable && !p_[j].done && (best == SIZE_MAX || p_[j].clock < p_[best].clock))
      best = j;
  if (best == SIZE_MAX) {
    for (const Participant& p : p_)
      if (!p.done) throw Error("simulated workers: every participant waits for another");
    return;
  }
  running_ = best;
  cv_[best]->notify_one();
}

void VirtualClocks::wait_turn_locked(std::unique_lock<std::mutex>& lk, size_t i) {
  cv_[i]->wait(lk, [&] { return running_ == i && p_[i].runnable; });
}

}  // namespace oops
