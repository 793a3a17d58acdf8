// Simulated workers for a split half phase: participants that take turns by clocks in time
// units, so that a run on one core shows what N workers would do (docs/cluster.md, "Simulated with
// parts").
#pragma once

#include <condition_variable>
#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

#include "core/types.hpp"

namespace oops {

// Virtual time for a split half phase on simulated workers (docs/cluster.md, "Simulated with
// parts"): the coordinator (participant 0) and the workers (1..N) are threads, but only one runs
// at a time, the one whose clock, in time units of the work it did, is the least (ties to the
// lowest), so that N workers are simulated on one core with the real rule and real jobs, and
// the same run gives the same clocks. A participant reports its work as it goes (report), and
// waits outside the clocks for a job or for results (block), until another gives it one
// (unblock: its clock is then at least the giver's). The one running keeps its turn while its
// clock is at most `slack` ahead of the least other's: fewer switches, and events out of order by
// at most that much.
class VirtualClocks {
 public:
  explicit VirtualClocks(size_t participants, Time slack = 0);
  // Which participant this thread is (set by the thread itself).
  static void set_self(size_t i);
  static size_t self();
  // Participant i starts (its Try's units are `units`): waits for its turn.
  void start(size_t i, Time units);
  // i's Try has counted `units` in all: its clock moves on by what it did since; it waits if
  // another is behind it.
  void report(size_t i, Time units);
  // i's clock moves on to `at` if it is behind (it waited for a job released then).
  void wait_until(size_t i, Time at);
  // i waits until another unblocks it and its turn comes.
  void block(size_t i);
  // j may run again, its clock at least `at` (if it was blocked).
  void unblock(size_t j, Time at);
  void finish(size_t i);  // i ends: the turn passes on
  Time clock(size_t i) const;
  Time latest() const;  // the largest clock: the simulated phase's length

 private:
  void pass_locked();  // gives the turn to the runnable participant with the least clock
  Time slack_;
  void wait_turn_locked(std::unique_lock<std::mutex>& lk, size_t i);
  struct Participant {
    Time clock = 0, mark = 0;
    bool runnable = true, done = false;
  };
  mutable std::mutex mu_;
  std::vector<Participant> p_;
  std::vector<std::unique_ptr<std::condition_variable>> cv_;
  size_t running_ = 0;
};

}  // namespace oops
