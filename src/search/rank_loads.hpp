// The MPI backend's rule for which rank gets the next job, and the scheduling constants it shares
// with the coordinator (docs/cluster.md, "Scheduling"); also replayed on simulated ranks
// (scaling.hpp).
#pragma once

#include <cstddef>
#include <set>
#include <utility>
#include <vector>

namespace oops {

// The scheduling rule's constants (the MPI backend's, and its replay on simulated ranks,
// scaling.hpp): the coordinator queues at most kJobsAhead jobs that no executor has taken, and
// each rank > 0 holds at most its threads + its lead, kJobsAheadPerRank jobs at first (so that a
// thread that ends one finds the next without waiting for a message). A rank whose threads ran
// out of jobs before more reached them (its jobs take less than a message's round trip) gets
// twice the lead, up to kMostJobsAheadPerRank (RankLoads::ran_dry).
inline constexpr size_t kJobsAhead = 256;
inline constexpr size_t kJobsAheadPerRank = 8;
inline constexpr size_t kMostJobsAheadPerRank = 256;

// Which rank > 0 the sender gives the next job (the MPI backend's rule, and its replay): the least
// loaded one that has room, a rank's load being its jobs in flight beyond its threads (negative
// while some of its threads are idle), ties going to the lowest rank. So every idle thread gets a
// job before any rank gets its lead, and the leads, which no other rank can take once sent, stay
// even: at the end of a phase no rank holds more than its share.
class RankLoads {
 public:
  // threads[r] for the ranks r = 1..threads.size() (rank 0 runs its jobs from the queue itself)
  explicit RankLoads(const std::vector<int>& threads);
  // The rank for the next job (1-based), or 0 if none has room.
  int pick() const;
  void sent(int rank);      // a job went to `rank`
  void returned(int rank);  // its result came back (or the job, unrun)
  // a thread of `rank` waited with no job there (it said so): its lead doubles
  void ran_dry(int rank);
  size_t in_flight(int rank) const { return in_flight_[static_cast<size_t>(rank - 1)]; }
  size_t lead(int rank) const { return ahead_[static_cast<size_t>(rank - 1)]; }
  size_t idle_threads() const;  // the threads, over all ranks, without a job

 private:
  long load(size_t i) const {
    return static_cast<long>(in_flight_[i]) - static_cast<long>(threads_[i]);
  }
  std::vector<size_t> threads_, in_flight_, ahead_;
  std::set<std::pair<long, int>> with_room_;  // (load, rank) of the ranks below their capacity
};

}  // namespace oops
