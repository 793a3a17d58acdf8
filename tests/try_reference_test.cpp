// The Searcher's Try against a plain one written here from the procedure its comments in
// src/search/search.cpp describe: run the ring one run() call per instruction, then offer every
// token in ascending order whose child fits its budget, priced by the requesting task's current
// distribution. The Searcher takes shortcuts (the ring runner, the precomputed initial
// distribution, the remembered largest numerator of a changed one); each phase here must give the
// same outcome and the same Try calls, tests, instructions and time units.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "domains/registry.hpp"
#include "machine/domain.hpp"
#include "machine/interpreter.hpp"
#include "search/search.hpp"

namespace oops {
namespace {

class PlainTry {
 public:
  PlainTry(const Experiment& x, const SearchState& st, Addr start, const std::vector<size_t>& ring)
      : m_(x.language(), x.limits) {
    m_.restore(st.frozen);
    m_.running_start = start;
    tapes_.resize(st.tasks.size());
    for (size_t k : ring) {
      const Task& task = st.tasks[k];
      const Domain* d = x.families[task.family].domain;
      tapes_[k] =
          std::make_unique<Tape>(make_task_tape(m_.limits, m_.lang.max_token(), d, task.instance));
      init_task_tape(*tapes_[k], start, x.initial_pattern(m_.lang, task.family));
    }
  }

  bool run_phase(Time T, const std::vector<size_t>& ring, size_t first, double P) {
    T_ = T;
    return try_rec(m_.a_frozen, ring, first, 0, P);
  }
  const SearchStats& stats() const { return stats_; }
  const Model& model() const { return m_; }

 private:
  Time limit_of(double P) const {
    const double budget = P * static_cast<double>(T_);
    return budget >= 9.0e18 ? INT64_MAX : static_cast<Time>(budget);
  }

  bool try_rec(Addr qp, std::vector<size_t> ring, size_t pos, Time t, double P) {
    ++stats_.try_calls;
    const size_t mark = log_.mark();
    log_.next_epoch();
    const Time limit = limit_of(P), t0 = t;
    const uint64_t steps0 = stats_.instructions;
    bool done = false, request = false;
    while (!ring.empty() && t <= limit) {
      Tape& tp = *tapes_[ring[pos]];
      if (ring.size() > 1 && tp.ip() == qp + 1) {
        request = true;
        break;
      }
      const RunResult r =
          run(m_, qp, tp, log_, t, limit, ring.size() > 1 ? 1 : INT64_MAX, stats_.instructions);
      if (r.stop == Stop::STEPS) {
        pos = (pos + 1) % ring.size();
      } else if (r.stop == Stop::SOLVED) {
        if (ring.size() == 1) {
          done = true;
          m_.a_frozen = qp;
          break;
        }
        ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(pos));
        if (pos == ring.size()) pos = 0;
      } else {
        request = r.stop == Stop::REQUEST;
        break;
      }
    }
    if (stats_.instructions > steps0) ++stats_.tests;
    stats_.time_units += t - t0;
    if (request) {
      const Tape& rt = *tapes_[ring[pos]];
      for (Token z = 1; z <= m_.lang.max_token() && !done; ++z) {
        const double pz =
            P * (static_cast<double>(rt.numerator(z)) / static_cast<double>(rt.denominator()));
        if (rt.numerator(z) <= 0 || limit_of(pz) < t) continue;
        m_.set_code(qp + 1, z);
        done = try_rec(qp + 1, ring, pos, t, pz);
      }
    }
    log_.undo_to(mark);
    return done;
  }

  Model m_;
  std::vector<std::unique_ptr<Tape>> tapes_;
  UndoLog log_;
  Time T_ = 2;
  SearchStats stats_;
};

// Returns whether the last phase solved the ring.
bool expect_same_phases(const Experiment& x, const SearchState& st, const std::vector<size_t>& ring,
                        Addr start, Addr qp, double P, std::vector<int> phases,
                        uint64_t least_try_calls) {
  bool solved = false;
  for (int phase : phases) {
    Searcher s(x);
    s.restore(st);
    s.set_T(Time{1} << phase);
    solved = s.search_phase(qp, start, ring, ring.size() - 1, P);
    PlainTry plain(x, st, start, ring);
    const bool plain_solved = plain.run_phase(Time{1} << phase, ring, ring.size() - 1, P);
    EXPECT_EQ(solved, plain_solved) << "phase " << phase;
    SearchStats::fields([&](const char* name, auto a,
                            auto b) { EXPECT_EQ(a, b) << "phase " << phase << ": " << name; },
                        s.stats(), plain.stats());
    EXPECT_GE(s.stats().try_calls, least_try_calls)
        << "phase " << phase << " searches too little to tell";
    if (solved && plain_solved) {
      EXPECT_EQ(s.model().a_frozen, plain.model().a_frozen);
      for (Addr a = qp + 1; a <= s.model().a_frozen; ++a)
        EXPECT_EQ(s.model().code[a], plain.model().code[a]);
    }
  }
  return solved;
}

// The fresh half of Hanoi n = 3 after the programs `oops run hanoi` froze before it (as the bench
// workload hanoi-ring-34): a ring of three tapes whose distributions boostq and incQ change.
TEST(TryReference, HanoiRingOfThreeWithChangedDistributions) {
  const Experiment x = load_experiment("hanoi");
  SearchState st =
      state_after(x, {"defnp 2toD grt c2 c2 endnp delD endnp 2toD", "defnp c1 calltp c2 endnp",
                      "mvdsk c3 boostq dec c3 dec c3 mvdsk c3 mvdsk c3 mvdsk"});
  std::vector<size_t> ring;
  for (size_t k = 0; k < st.tasks.size() && ring.size() < 3; ++k)
    if (st.tasks[k].family == x.family_of("hanoi")) ring.push_back(k);
  st.next = ring.back();
  expect_same_phases(x, st, ring, st.frozen.a_frozen() + 1, st.frozen.a_frozen(), 0.5, {26, 29},
                     100000);
}

// The first 1^n2^n task from the start, up to the phase that solves it.
TEST(TryReference, SymmetryFirstTaskUpToItsSolution) {
  const Experiment x = load_experiment("symmetry");
  const SearchState st = state_after(x, {});
  EXPECT_TRUE(expect_same_phases(x, st, {0}, st.frozen.a_frozen() + 1, st.frozen.a_frozen(), 0.5,
                                 {17, 18}, 400));
}

}  // namespace
}  // namespace oops
