#include "search/threads.hpp"

#include <algorithm>

namespace oops {

ThreadBackend::ThreadBackend(const Experiment& x, int threads, double split_fraction,
                             double min_budget, bool simulated)
    : threads_(threads),
      split_fraction_(split_fraction),
      min_budget_(min_budget),
      simulated_(simulated),
      workers_(x, threads) {}

ThreadBackend::~ThreadBackend() = default;

bool ThreadBackend::search(Try& root, const HalfPhase& h, TryMonitor& monitor) {
  if ((threads_ <= 1 && !simulated_) || h.P * static_cast<double>(root.T()) < min_budget_)
    return root.search(h.root, h.ring, h.first, 0, h.P);  // not worth the threads
  JobQueue q(root.setup(h));
  std::unique_ptr<VirtualClocks> clocks;
  if (simulated_) {
    // a turn lasts up to 2^-16 of the half's budget (at least 2^12 units): a job of Hanoi's long
    // phases is thousands of times longer, and the switches (tens of microseconds) stay few
    const Time budget = static_cast<Time>(h.P * static_cast<double>(root.T()));
    clocks = std::make_unique<VirtualClocks>(static_cast<size_t>(threads_) + 1,
                                             std::max<Time>(budget >> 16, Time{1} << 12));
    q.set_virtual(clocks.get());
    VirtualClocks::set_self(0);
    clocks->start(0, root.stats().time_units);
  }
  return search_split(
      root, h, monitor, h.P * split_fraction_, q,
      [this](JobQueue& jobs) { return workers_.start(jobs); }, counts_, job_log_);
}

}  // namespace oops
