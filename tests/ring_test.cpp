// The ring runner (Runner, machine/interpreter.hpp) against the way Try ran a ring before it
// existed: one run() call per instruction of each task in turn, with the request found before the
// call. Random programs on rings of 1-4 tapes of the hanoi and symmetry experiments, with the
// domain's compiled goal test, the virtual one, or a mix of tapes with and without a domain: every
// call must stop the same way at the same ring position, with the same time, instruction count,
// undo log and tapes.
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "domains/registry.hpp"
#include "machine/domain.hpp"
#include "machine/interpreter.hpp"

namespace oops {
namespace {

// A domain that forwards to another one but compiles no goal test into the loop.
class Forward : public Domain {
 public:
  explicit Forward(const Domain* d) : d_(d) {}
  std::string name() const override { return d_->name(); }
  void check_instance(int64_t n) const override { d_->check_instance(n); }
  void init(Tape& tp, int64_t n) const override { d_->init(tp, n); }
  bool solved(const Tape& tp, Time* cost) const override { return d_->solved(tp, cost); }
  GoalTiming goal_timing() const override { return d_->goal_timing(); }

 private:
  const Domain* d_;
};

// Try's step 1 as it was written with run(): the reference for the ring runner.
RunResult step_by_step(const Model& m, Addr qp, Tape* const* tapes, const size_t* ring, size_t n,
                       size_t& pos, UndoLog& log, Time& t, Time limit, uint64_t& steps) {
  for (;;) {
    Tape& tp = *tapes[ring[pos]];
    // a goal tested at the end is tested there first: run() finds the request and tests it
    const bool at_end = tp.domain && tp.domain->goal_timing() == GoalTiming::AT_END;
    if (n > 1 && tp.ip() == qp + 1 && !at_end) return {Stop::REQUEST, nullptr};
    const RunResult r = run(m, qp, tp, log, t, limit, n > 1 ? 1 : INT64_MAX, steps);
    if (r.stop != Stop::STEPS || n == 1) return r;
    if (++pos == n) pos = 0;
  }
}

struct Ring {
  std::vector<std::unique_ptr<Tape>> owned;
  std::vector<Tape*> tapes;
  UndoLog log;
};

// `solver_1`: a program that solves instance 1, put in front of some of the random programs
void check_experiment(const char* experiment, const char* solver_1, int programs, uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto below = [&](uint64_t n) { return static_cast<int64_t>(rng() % n); };
  const Experiment x = load_experiment(experiment);
  const size_t family = x.families.size() - 1;
  const Domain* domain = x.families[family].domain;
  Forward forward(domain);
  int solved = 0, requests = 0, mixed = 0;
  for (int it = 0; it < programs; ++it) {
    Limits lim;
    lim.ds = 8 + below(60);
    lim.Ds = 8 + below(60);
    lim.cs = 2 + below(10);
    lim.fns = 1 + below(6);
    lim.pats = 1 + below(4);
    Model m(x.language(), lim);
    const Token max_token = m.lang.max_token();
    std::vector<Token> prog;
    if (below(4) == 0) prog = m.lang.parse(solver_1);
    for (int64_t k = 1 + below(20); k > 0; --k)
      prog.push_back(below(16) == 0 ? 0 : static_cast<Token>(1 + below(max_token)));
    const Program program = m.setup_programs({}, prog);
    const Addr start = program.start;
    const Addr qp = program.end - (below(3) == 0 ? below(3) : 0);

    const size_t n_tapes = 1 + static_cast<size_t>(below(4));
    const int64_t path = below(4);  // 0, 1: the compiled goal test; 2: virtual; 3: a mix
    Ring a, b;
    for (Ring* r : {&a, &b}) {
      for (size_t k = 0; k < n_tapes; ++k) {
        r->owned.push_back(std::make_unique<Tape>(
            make_task_tape(lim, max_token, domain, 1 + static_cast<int64_t>(k))));
        init_task_tape(*r->owned.back(), start, x.initial_pattern(m.lang, family));
        r->tapes.push_back(r->owned.back().get());
      }
    }
    for (size_t k = 0; k < n_tapes; ++k) {
      const Domain* d = path == 2   ? &forward
                        : path == 3 ? (k % 3 == 0   ? domain
                                       : k % 3 == 1 ? &forward
                                                    : nullptr)
                                    : domain;
      a.tapes[k]->domain = b.tapes[k]->domain = d;
    }
    std::vector<size_t> ring(n_tapes);
    for (size_t k = 0; k < n_tapes; ++k) ring[k] = k;
    const Runner runner = ring_runner(m.lang, a.tapes.data(), ring.data(), ring.size());
    mixed += path == 3 && n_tapes > 1;

    a.log.next_epoch();
    b.log.next_epoch();
    std::vector<uint64_t> initial;
    for (Tape* tp : a.tapes) initial.push_back(tp->hash());
    const Time limit = below(3) == 0 ? below(30) : below(20000);
    Time ta = below(3), tb = ta;
    uint64_t sa = 0, sb = 0;
    size_t pa = static_cast<size_t>(below(static_cast<uint64_t>(n_tapes))), pb = pa;
    // as Try does: a solved task leaves the ring, the others go on from the next position
    while (!ring.empty()) {
      LoopCall call{.m = &m,
                    .log = &a.log,
                    .tapes = a.tapes.data(),
                    .ring = ring.data(),
                    .n = ring.size(),
                    .pos = pa,
                    .qp = qp,
                    .t = ta,
                    .limit = limit,
                    .steps = sa};
      const RunResult ra = runner(call);
      ta = call.t;
      pa = call.pos;
      sa = call.steps;
      const RunResult rb =
          step_by_step(m, qp, b.tapes.data(), ring.data(), ring.size(), pb, b.log, tb, limit, sb);
      ASSERT_EQ(ra.stop, rb.stop) << experiment << " program " << it;
      ASSERT_EQ(std::string(ra.reason ? ra.reason : ""), std::string(rb.reason ? rb.reason : ""));
      ASSERT_EQ(pa, pb);
      ASSERT_EQ(ta, tb);
      ASSERT_EQ(sa, sb);
      ASSERT_EQ(a.log.size(), b.log.size());
      for (size_t k = 0; k < n_tapes; ++k) ASSERT_EQ(a.tapes[k]->hash(), b.tapes[k]->hash());
      requests += ra.stop == Stop::REQUEST;
      if (ra.stop != Stop::SOLVED) break;
      ++solved;
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(pa));
      if (pa == ring.size()) pa = pb = 0;
    }
    a.log.undo_to(0);
    for (size_t k = 0; k < n_tapes; ++k)
      ASSERT_EQ(a.tapes[k]->hash(), initial[k]) << "undo is not exact";
  }
  // the programs reach every way a ring stops
  EXPECT_GT(solved, 0) << experiment;
  EXPECT_GT(requests, 0) << experiment;
  EXPECT_GT(mixed, 0) << experiment;
}

TEST(RingRunner, TakesTurnsAsRunDoesStepByStep) {
  check_experiment("hanoi", "mvdsk", 2000, 11);
  check_experiment("symmetry", "1toD 2toD", 2000, 12);
}

}  // namespace
}  // namespace oops
