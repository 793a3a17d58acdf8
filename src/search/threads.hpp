// The thread backend (docs/runs.md, "Threads"; docs/search.md, "Phase backends"): the
// coordinator, this thread, searches the top of the tree with its Try and hands every subtree
// below a probability out as a job, in the sequential order; worker threads, each with a Try of
// its own, replay a job's path and search its batch; merge_phase gives the sequential search's
// outcome and counters.
#pragma once

#include <memory>
#include <vector>

#include "search/backend.hpp"

namespace oops {

class ThreadBackend final : public PhaseBackend {
 public:
  // `threads` workers; subtrees below split_fraction of a half's probability become jobs, and
  // only halves with a budget P*T of at least min_budget are split (smaller ones run in root).
  ThreadBackend(const Experiment& x, int threads, double split_fraction, double min_budget);
  ~ThreadBackend() override;
  bool search(Try& root, const HalfPhase& h, TryMonitor& monitor) override;
  void reset() override { workers_.clear(); }
  uint64_t jobs_handed_out() const override { return jobs_handed_out_; }
  uint64_t solutions_from_jobs() const override { return solutions_from_jobs_; }

 private:
  const Experiment& x_;
  int threads_;
  double split_fraction_, min_budget_;
  std::vector<std::unique_ptr<Try>> workers_;
  uint64_t jobs_handed_out_ = 0, solutions_from_jobs_ = 0;
};

}  // namespace oops
