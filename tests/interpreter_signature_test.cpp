// The interpreter's behaviour signature (like Stockfish's bench number): thousands of random
// programs, run on the hanoi and symmetry languages with small capacities so that every kind of
// halt occurs, hashed over everything a run decides: how it stopped and why, the time units, the
// instruction count, the undo log's length and the whole tape. Then the log must restore the tape.
//
// A change to the interpreter that is meant to change no behaviour must keep the value; one that
// changes behaviour on purpose updates it and says so in its commit message. History: the
// interpreter as first written (06a8306) gave 0x957d4616a67e8be7, and every speed-up of the loop
// was checked against it; main's merge 5533f75 changed behaviour on purpose (the step of an
// instruction cut off by the pre-charge rule is given back, base-relative indices saturate, bias
// changes are counted in Tape::BIASED) and gave 0x203a10100dc2ab3e; keeping dp and the ip in
// registers (dp is logged only if a run changes it, the ip once per run: other undo logs,
// identical tapes, times and counts; the hash without the log length, 0x0e250e2f195bfd0a, is
// unchanged) gave 0x80d9e79237c840f6; the symmetry experiment's boosts c2, defnp, calltp, endnp
// (instead of c1, c2; its initial distribution is part of every tape hashed) gave
// 0xe9fd4095fbff334d; grt before div in the symmetry and hanoi opcode orders gave
// 0xdecbe1cbd8e6c202; boostq boosted too in symmetry's distribution gives the value below.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "domains/registry.hpp"
#include "machine/domain.hpp"
#include "machine/interpreter.hpp"

namespace oops {
namespace {

constexpr uint64_t SIGNATURE = 0x08e686865555baf8ull;  // see the file comment

// A domain that forwards to another one but compiles no goal test into the loop, so that run()
// takes its generic path through the virtual solved().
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

struct Hash {
  uint64_t h = 1469598103934665603ull;  // FNV-1a
  void add(uint64_t v) {
    for (int b = 0; b < 8; ++b) {
      h ^= (v >> (8 * b)) & 0xff;
      h *= 1099511628211ull;
    }
  }
  void add(const char* s) {
    add(uint64_t{s != nullptr});
    for (; s && *s; ++s) add(static_cast<uint64_t>(*s));
  }
};

const char* const SOLVERS[] = {
    "defnp 2toD grt c2 c2 endnp boostq delD delD bsf 2toD fromD delD delD delD fromD bsf by2 bsf "
    "by2 fromD delD delD fromD cpnb bsf",
    "defnp c1 calltp c2 endnp",
    "c3 dec boostq defnp c4 calltp c3 c5 calltp endnp",
};

// Runs `programs` random programs of the experiment and adds each outcome to h.
void sign(const char* experiment, int programs, uint64_t seed, Hash& h) {
  std::mt19937_64 rng(seed);
  auto below = [&](uint64_t n) { return static_cast<int64_t>(rng() % n); };
  const Experiment x = load_experiment(experiment);
  const size_t family = x.families.size() - 1;
  for (int it = 0; it < programs; ++it) {
    Limits lim;
    lim.ds = 8 + below(60);
    lim.Ds = 8 + below(60);
    lim.cs = 2 + below(10);
    lim.fns = 1 + below(6);
    lim.pats = 1 + below(4);
    Model m(x.language(), lim);
    const Token max_token = m.lang.max_token();
    auto random_tokens = [&](int64_t len) {
      std::vector<Token> p;
      for (int64_t i = 0; i < len; ++i)
        p.push_back(below(16) == 0 ? 0 : static_cast<Token>(1 + below(max_token)));
      return p;
    };
    // frozen programs q^1, q^2: random ones or published solvers
    std::vector<std::vector<Token>> found;
    for (int64_t k = below(3); k > 0; --k)
      found.push_back(below(2) ? m.lang.parse(SOLVERS[below(2)]) : random_tokens(1 + below(12)));
    // the program under test: random tokens (0 = a gap), often around a published solver
    std::vector<Token> prog;
    const int64_t mode = below(4);
    if (mode == 0) prog = m.lang.parse(SOLVERS[below(3)]);
    for (const Token z : random_tokens((mode == 0 ? 0 : 1) + below(25))) prog.push_back(z);
    if (mode == 1) {
      const std::vector<Token> s = m.lang.parse(SOLVERS[below(3)]);
      prog.insert(prog.begin() + below(prog.size()), s.begin(), s.end());
    }
    const Program program = m.setup_programs(found, prog);
    const Addr start = program.start;
    const Addr qp = program.end - (below(4) == 0 ? below(3) : 0);

    const int64_t n = 1 + below(experiment[0] == 'h' ? 6 : 8);
    Tape tp = make_task_tape(lim, max_token, x.families[family].domain, n);
    init_task_tape(tp, start, x.initial_pattern(m.lang, family));
    Forward forward(tp.domain);
    const int64_t path = below(4);  // 0, 1: the domain's own loop; 2: virtual goal; 3: no domain
    if (path == 2) tp.domain = &forward;
    if (path == 3) tp.domain = nullptr;

    UndoLog log;
    log.next_epoch();
    const uint64_t before = tp.hash();
    const size_t mark = log.mark();
    const Time limit = below(3) == 0 ? below(20) : below(20000);
    Time t = below(3);
    uint64_t steps = 0;
    for (int64_t call = 1 + below(5); call > 0; --call) {
      const int64_t max_steps = below(3) == 0 ? 1 + below(4) : INT64_MAX;
      if (below(8) == 0) log.next_epoch();
      const RunResult r = run(m, qp, tp, log, t, limit, max_steps, steps);
      h.add(static_cast<uint64_t>(r.stop));
      h.add(r.reason);
      h.add(static_cast<uint64_t>(t));
      h.add(steps);
      h.add(log.size());
      h.add(tp.hash());
      if (r.stop != Stop::STEPS) break;
    }
    log.undo_to(mark);
    ASSERT_EQ(tp.hash(), before) << experiment << " program " << it << ": undo is not exact";
  }
}

TEST(InterpreterSignature, RandomProgramsKeepTheirBehaviour) {
  Hash h;
  sign("hanoi", 3000, 1, h);
  sign("symmetry", 3000, 2, h);
  EXPECT_EQ(h.h, SIGNATURE) << "interpreter behaviour changed: signature 0x" << std::hex << h.h;
}

}  // namespace
}  // namespace oops
