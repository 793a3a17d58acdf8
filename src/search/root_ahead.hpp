// Root runs ahead (docs/search.md, "Root runs ahead"): the next task's root run, computed on a
// thread of its own while the driver's Try runs the current task's.
//
// Once a universal solver is found, an incremental run solves task after task at the root of the
// prolongation half: each such root run is one sequential program (continue_root, try.cpp), and
// while it runs the split backend's workers wait. A task solved that way freezes nothing new, so
// the next task's root run is the same program, from the same start, on the next task's tape.
// RootAhead runs it meanwhile on the otherwise idle core and keeps its state at instruction
// boundaries; the driver's Try continues a root run from the furthest state its phase's budget
// covers, as from one of its own. A state is only ever taken for the same task, start and frozen
// code, and a run is a function of those alone (Domain::continuable), so every result and count
// is the sequential search's; only the wall time and the work skipped (Work) change. A guess that
// turns out wrong (the task was solved by a new program) costs only the idle core's time.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "experiment/experiment.hpp"
#include "machine/model.hpp"
#include "machine/tape.hpp"
#include "search/try.hpp"

namespace oops {

class RootAhead {
 public:
  explicit RootAhead(const Experiment& x);
  ~RootAhead();
  RootAhead(const RootAhead&) = delete;
  RootAhead& operator=(const RootAhead&) = delete;

  // The run to compute: the task `task` of the driver's list (`which`), its program starting at
  // `start` on the frozen code `frozen` (the root prefix is all of it), within `limit` time units
  // of its start. The same run aimed at again with a larger limit goes on from where it stands; a
  // new one starts afresh, and the states of the one before stay takeable until the next.
  void aim(size_t task, const Task& which, Addr start, const FrozenCode& frozen, Time limit);
  // Nothing to run until the next aim (the states kept stay takeable).
  void pause();
  // The thread runs only while the driver is in a root run, when the backend's workers wait (a
  // split half's jobs keep every core busy).
  void set_driver_in_root(bool on);
  // The furthest kept state of the run (task, which, start, m's frozen code) that is at most
  // `max_t` time units and more than `beyond` instructions from its start, into `out`; false if
  // there is none.
  bool take(size_t task, const Task& which, Addr start, const Model& m, Time max_t, uint64_t beyond,
            RootState& out);

  // For tests: blocks until the thread cannot go on: the run aimed at stopped or reached its
  // limit, or the driver is not in a root run.
  void wait_until_idle();
  uint64_t states_taken() const;

 private:
  struct Run;
  void work();
  bool runnable() const;  // under mu_
  void publish(Run& r);   // under mu_

  const Experiment& x_;
  mutable std::mutex mu_;
  std::condition_variable wake_, idle_;
  bool quit_ = false, driver_in_root_ = false, aimed_ = false;
  RootState aim_;          // the identity aimed at (t, instructions and cells unused)
  Time limit_ = 0;         // ... and its limit
  uint64_t serial_ = 0;    // grows with every new identity
  Time stuck_at_ = -1;     // the limit at which the run was interrupted (it waits for more)
  bool finished_ = false;  // the run stopped (solved, halted, requested a token)
  bool running_ = false;   // the thread is in a chunk
  // the states kept: per power of two of their time the latest, for the current identity and the
  // one before (which the driver may still be taking from)
  std::vector<RootState> kept_, kept_before_;
  uint64_t taken_ = 0;
  std::unique_ptr<Run> run_;  // the thread's own: model, tape, log (touched by it alone)
  std::thread thread_;
};

}  // namespace oops
