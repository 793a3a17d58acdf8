#include "search/rank_loads.hpp"

#include <algorithm>

#include "core/types.hpp"

namespace oops {

RankLoads::RankLoads(const std::vector<int>& threads) {
  for (size_t i = 0; i < threads.size(); ++i) {
    threads_.push_back(static_cast<size_t>(std::max(1, threads[i])));
    in_flight_.push_back(0);
    ahead_.push_back(kJobsAheadPerRank);
    with_room_.insert({load(i), static_cast<int>(i + 1)});
  }
}

int RankLoads::pick() const { return with_room_.empty() ? 0 : with_room_.begin()->second; }

size_t RankLoads::idle_threads() const {
  size_t idle = 0;
  for (size_t i = 0; i < threads_.size(); ++i)
    if (in_flight_[i] < threads_[i]) idle += threads_[i] - in_flight_[i];
  return idle;
}

void RankLoads::sent(int rank) {
  const size_t i = static_cast<size_t>(rank - 1);
  with_room_.erase({load(i), rank});
  ++in_flight_[i];
  if (in_flight_[i] < threads_[i] + ahead_[i]) with_room_.insert({load(i), rank});
}

void RankLoads::returned(int rank) {
  const size_t i = static_cast<size_t>(rank - 1);
  if (in_flight_[i] == 0)
    throw Error("cluster: a result from rank " + std::to_string(rank) +
                " beyond the jobs it was sent");
  with_room_.erase({load(i), rank});
  --in_flight_[i];
  with_room_.insert({load(i), rank});
}

void RankLoads::ran_dry(int rank) {
  const size_t i = static_cast<size_t>(rank - 1);
  ahead_[i] = std::min(kMostJobsAheadPerRank, 2 * ahead_[i]);
  if (in_flight_[i] < threads_[i] + ahead_[i]) with_room_.insert({load(i), rank});
}

}  // namespace oops
