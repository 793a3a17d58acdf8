// A phase backend runs one half phase's Try (docs/search.md, "Phase backends"): in this thread
// (SequentialBackend), split over worker threads (ThreadBackend, threads.hpp), or elsewhere. The
// driver calls it and knows no more; a backend that splits the search uses search_split
// (split.hpp: Try's hooks for the coordinator, run_job for a worker), the plain-data PhaseSetup,
// Job and JobResult (job.hpp), and merge_phase (merge.hpp), so that its result is the sequential
// one.
#pragma once

#include <cstdint>
#include <utility>

#include "search/job.hpp"
#include "search/try.hpp"

namespace oops {

// The split fraction a backend uses unless told otherwise (--split-fraction): subtrees below 1/4096
// of a half's probability become jobs, thousands a half. It does not shrink with the workers: a
// finer split gives Hanoi's phases more, smaller jobs (at 1/65536 they keep 0.9 of N on 64 ranks),
// but makes the coordinator walk more of the tree alone, and for the snake that walk runs the
// physics: at 1/65536 it is 9-35 % of the work, and the snake scales worse than at 1/4096
// (docs/cluster.md, "Scaling": measure a run's jobs with --job-log and oops scaling to choose).
inline constexpr double kDefaultSplitFraction = 1.0 / 4096;
// The budget P*T below which a half phase runs unsplit unless told otherwise (--split-budget):
// smaller phases are not worth the threads.
inline constexpr double kDefaultSplitBudget = 1 << 20;

class PhaseBackend {
 public:
  virtual ~PhaseBackend() = default;
  // Searches the half phase `h` on `root`, the driver's Try, whose tapes begin_half() initialised
  // and whose monitor is the driver's (a stop request, progress). Returns whether it was solved;
  // root's counters, code, a_frozen and solved results are then those of root.search() on its
  // own, and root.stopped() says whether the search was stopped before its end.
  virtual bool search(Try& root, const HalfPhase& h, TryMonitor& monitor) = 0;
  // Drops what it keeps between phases (workers' tapes), e.g. after a restore.
  virtual void reset() {}
  // Jobs handed out and solutions found in jobs, over all its searches (tests).
  virtual uint64_t jobs_handed_out() const { return 0; }
  virtual uint64_t solutions_from_jobs() const { return 0; }
  // The parts that running jobs gave to waiting workers, over all its searches.
  virtual uint64_t parts_given() const { return 0; }
  // Jobs sent to other processes (MPI ranks > 0), over all its searches.
  virtual uint64_t jobs_sent_away() const { return 0; }
  // Parts that jobs on other processes gave away, over all its searches.
  virtual uint64_t parts_from_away() const { return 0; }
  // Jobs that other processes gave back unrun, for threads waiting elsewhere.
  virtual uint64_t jobs_given_back() const { return 0; }
  // Where a backend that splits gives what each split half phase cost (none: nowhere).
  void set_job_log(JobLog log) { job_log_ = std::move(log); }

 protected:
  JobLog job_log_;
};

class SequentialBackend final : public PhaseBackend {
 public:
  bool search(Try& root, const HalfPhase& h, TryMonitor& /*monitor*/) override {
    return root.search(h.root, h.ring, h.first, 0, h.P);
  }
};

}  // namespace oops
