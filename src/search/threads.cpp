#include "search/threads.hpp"

namespace oops {

ThreadBackend::ThreadBackend(const Experiment& x, int threads, double split_fraction,
                             double min_budget)
    : threads_(threads),
      split_fraction_(split_fraction),
      min_budget_(min_budget),
      workers_(x, threads) {}

ThreadBackend::~ThreadBackend() = default;

bool ThreadBackend::search(Try& root, const HalfPhase& h, TryMonitor& monitor) {
  if (threads_ <= 1 || h.P * static_cast<double>(root.T()) < min_budget_)
    return root.search(h.root, h.ring, h.first, 0, h.P);  // not worth the threads
  JobQueue q(root.setup(h));
  return search_split(
      root, h, monitor, h.P * split_fraction_, q,
      [this](JobQueue& jobs) { return workers_.start(jobs); }, counts_, job_log_);
}

}  // namespace oops
