// Test helpers for split half phases (search/split.hpp): one half searched sequentially beside a
// coordinator set up for the same half, and the check that a split search of it ended as the
// sequential one did.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "search/job_walk.hpp"
#include "search/try.hpp"

namespace oops::test {

class NeverStop final : public TryMonitor {
 public:
  bool should_stop() override { return false; }
};

// The half phase from the experiment's frozen code on `ring` at T = 2^phase: `seq` has searched
// it; `coord` has begun it, for a split search.
// search_split's executors that are these threads.
inline Executors as_executors(std::vector<std::thread> threads) {
  auto owned = std::make_shared<std::vector<std::thread>>(std::move(threads));
  return {owned->size(), [owned] {
            for (std::thread& t : *owned) t.join();
          }};
}

struct SplitHalf {
  SplitHalf(const Experiment& x, std::vector<size_t> ring, int phase) : seq(x), coord(x) {
    root = seq.model().a_frozen;
    h = {root, root + 1, std::move(ring), 0, 1.0};
    seq.set_T(Time{1} << phase);
    coord.set_T(Time{1} << phase);
    seq.begin_half(h);
    solved = seq.search(h.root, h.ring, h.first, 0, h.P);
    coord.begin_half(h);
  }
  // The split search's outcome, counters and solution are the sequential search's.
  void expect_same(bool split_solved, const std::string& where) const {
    EXPECT_EQ(split_solved, solved) << where;
    EXPECT_EQ(coord.stats(), seq.stats()) << where;
    if (!solved) return;
    ASSERT_EQ(coord.model().a_frozen, seq.model().a_frozen) << where;
    for (Addr a = root + 1; a <= seq.model().a_frozen; ++a)
      EXPECT_EQ(coord.model().code[static_cast<size_t>(a)],
                seq.model().code[static_cast<size_t>(a)])
          << where;
  }

  Try seq, coord;
  Addr root = 0;
  HalfPhase h;
  bool solved = false;
};

}  // namespace oops::test
