// The thread backend (docs/runs.md, "Threads"; docs/search.md, "Phase backends"): the
// coordinator, this thread, searches the top of the tree with its Try and hands every subtree
// below a probability out as a job, in the sequential order; worker threads, each with a Try of
// its own, replay a job's path and search its batch; merge_phase gives the sequential search's
// outcome and counters. The mechanism is search_split (split.hpp), shared with the MPI backend.
#pragma once

#include "search/backend.hpp"
#include "search/split.hpp"

namespace oops {

class ThreadBackend final : public PhaseBackend {
 public:
  // `threads` workers; subtrees below split_fraction of a half's probability become jobs, and
  // only halves with a budget P*T of at least min_budget are split (smaller ones run in root).
  // simulated: the workers take turns by their clocks in time units (VirtualClocks), so that
  // the job log tells how long each half would take on `threads` workers
  ThreadBackend(const Experiment& x, int threads, double split_fraction, double min_budget,
                bool simulated = false);
  ~ThreadBackend() override;
  bool search(Try& root, const HalfPhase& h, TryMonitor& monitor) override;
  void reset() override { workers_.reset(); }
  uint64_t jobs_handed_out() const override { return counts_.jobs_handed_out; }
  uint64_t solutions_from_jobs() const override { return counts_.solutions_from_jobs; }
  uint64_t parts_given() const override { return counts_.parts_given; }

 private:
  int threads_;
  double split_fraction_, min_budget_;
  bool simulated_;
  WorkerPool workers_;
  SplitCounts counts_;
};

}  // namespace oops
