// The undo log (docs/search.md, "Try"): whatever a prefix does, undoing the log back to a mark
// restores the tape bitwise, also for nested marks with one epoch per mark as Try uses them.
#include <gtest/gtest.h>

#include <random>

#include "domains/registry.hpp"
#include "rig.hpp"

namespace oops::test {
namespace {

// ---------------------------------------------------------------------------------------------
// UndoLog itself

TEST(UndoLog, SavesACellOncePerEpoch) {
  Cell c{5, 0};
  UndoLog log;
  log.set(c, 6);
  log.set(c, 7);
  EXPECT_EQ(log.size(), 1u);
  EXPECT_EQ(c.v, 7);
  log.next_epoch();
  const size_t m = log.mark();
  log.set(c, 8);
  log.set(c, 9);
  EXPECT_EQ(log.size(), 2u);
  log.undo_to(m);
  EXPECT_EQ(c.v, 7);
  log.undo_to(0);
  EXPECT_EQ(c.v, 5);
  EXPECT_EQ(log.size(), 0u);
}

TEST(UndoLog, NestedMarkWithoutNewEpochDoesNotRestore) {
  // why Try starts a new epoch per invocation: without it a cell first saved before the inner mark
  // is not saved again, and undoing to the inner mark leaves its newer value
  Cell c{5, 0};
  UndoLog log;
  log.set(c, 6);
  const size_t m = log.mark();
  log.set(c, 7);
  log.undo_to(m);
  EXPECT_EQ(c.v, 7);
  log.next_epoch();
  const size_t m2 = log.mark();
  log.set(c, 8);
  log.undo_to(m2);
  EXPECT_EQ(c.v, 7);
  log.undo_to(0);
  EXPECT_EQ(c.v, 5);
}

TEST(UndoLog, InterpreterNestedRunsNeedEpochs) {
  Rig r(full_language(), "c1 c2 c3");
  r.log.next_epoch();
  ASSERT_EQ(r.run(100, 1).stop, Stop::STEPS);
  Tape mid = clone(*r.tp);
  const size_t m = r.log.mark();  // no next_epoch(): dp and the frame ip are not saved again
  ASSERT_EQ(r.run(100, 1).stop, Stop::STEPS);
  r.log.undo_to(m);
  EXPECT_FALSE(r.tp->same_values(mid));
  EXPECT_EQ(r.tp->dp(), 2);
  // with a new epoch the same two steps undo exactly
  Rig s(full_language(), "c1 c2 c3");
  s.log.next_epoch();
  ASSERT_EQ(s.run(100, 1).stop, Stop::STEPS);
  Tape mid2 = clone(*s.tp);
  s.log.next_epoch();
  const size_t m2 = s.log.mark();
  ASSERT_EQ(s.run(100, 1).stop, Stop::STEPS);
  s.log.undo_to(m2);
  EXPECT_TRUE(s.tp->same_values(mid2));
}

TEST(Tape, HashAndSameValuesSeeEveryCell) {
  Rig r(full_language(), "c1", &Hanoi::instance(), 3);
  Tape a = clone(*r.tp);
  EXPECT_TRUE(a.same_values(*r.tp));
  EXPECT_EQ(a.hash(), r.tp->hash());
  for (int64_t i : {int64_t{0}, r.tp->size() / 2, r.tp->size() - 1}) {
    Tape b = clone(*r.tp);
    b.init_set(i, b.get(i) + 1);
    EXPECT_FALSE(b.same_values(a)) << i;
    EXPECT_NE(b.hash(), a.hash()) << i;
  }
}

TEST(Tape, InitIsDeterministic) {
  Experiment x = load_experiment("hanoi");
  x.limits = small_limits();
  const Language lang = x.language();
  for (size_t f = 0; f < 2; ++f) {
    {  // two fresh tapes: bitwise equal
      Tape a = make_task_tape(x.limits, lang.max_token(), x.families[f].domain, 4);
      Tape b = make_task_tape(x.limits, lang.max_token(), x.families[f].domain, 4);
      init_task_tape(a, 34, x.initial_pattern(lang, f));
      init_task_tape(b, 34, x.initial_pattern(lang, f));
      EXPECT_TRUE(a.same_values(b));
    }
    Tape a = make_task_tape(x.limits, lang.max_token(), x.families[f].domain, 4);
    Tape b = make_task_tape(x.limits, lang.max_token(), x.families[f].domain, 4);
    // dirty b first: re-initialisation must reset everything a run can change
    for (int64_t i = 0; i < b.size(); ++i) b.init_set(i, 12345);
    init_task_tape(a, 34, x.initial_pattern(lang, f));
    init_task_tape(b, 34, x.initial_pattern(lang, f));
    // re-initialising a used tape resets every pointer, the main frame, pats[0] and the domain
    // cells; stack contents above the pointers keep stale values (they are only reachable by
    // setdp upward, B15)
    EXPECT_EQ(a.ds_values(), b.ds_values());
    EXPECT_EQ(a.Ds_values(), b.Ds_values());
    EXPECT_EQ(a.ip(), b.ip());
    EXPECT_EQ(a.cp(), b.cp());
    EXPECT_EQ(a.base(), b.base());
    EXPECT_EQ(a.denominator(), b.denominator());
    for (Token z = 1; z <= lang.max_token(); ++z) EXPECT_EQ(a.numerator(z), b.numerator(z));
    for (int64_t k = 0; k < a.domain_cells(); ++k)
      EXPECT_EQ(a.get(a.dom0() + k), b.get(b.dom0() + k));
    for (int64_t k = 0; k < Tape::HEADER; ++k) EXPECT_EQ(a.get(k), b.get(k));
  }
}

// ---------------------------------------------------------------------------------------------
// property test: random programs on the tapes of the hanoi experiment

struct Stats {
  int runs = 0, halts = 0, interrupts = 0, requests = 0, solved = 0, tape_code = 0, nested = 0;
};

class TapeCodeSeen : public TraceSink {
 public:
  bool seen = false;
  void step(const Model&, const Tape&, Addr ip, Token) override { seen = seen || ip < 0; }
};

class RandomPrograms {
 public:
  explicit RandomPrograms(uint64_t seed) : rng_(seed) {
    x_ = load_experiment("hanoi");
    x_.limits = small_limits();
    x_.limits.ds = 64;  // small, so that overflows happen too
    x_.limits.cs = 16;
    x_.limits.fns = 8;
    lang_ = std::make_unique<Language>(x_.language());
    for (const char* w :
         {"c0",     "c1",     "c2",   "c3",    "c4",     "c5",    "qot",    "bsf",
          "bsjmp",  "def",    "dof",  "ret",   "rt0",    "up",    "cpn",    "cpnb",
          "toD",    "fromD",  "delD", "defnp", "calltp", "endnp", "1toD",   "2toD",
          "mvdsk",  "xSA",    "xAD",  "exec",  "incQ",   "decQ",  "boostq", "pushpat",
          "poppat", "setpat", "dec",  "topf",  "intpf",  "getq",  "insq",   "oldq",
          "jmp1",   "pip",    "by2",  "mul",   "powr",   "ex"})
      useful_.push_back(lang_->token(w));
  }

  Token token() {
    if (coin(2)) return useful_[pick(useful_.size())];
    return static_cast<Token>(1 + pick(static_cast<size_t>(lang_->max_token())));
  }
  std::vector<Token> tokens(size_t n) {
    std::vector<Token> v;
    for (size_t k = 0; k < n; ++k) v.push_back(token());
    return v;
  }
  // a program that quotes code onto ds and runs it with bsf, or builds a self-made function
  std::vector<Token> tape_code_program(int64_t dp0) {
    std::vector<Token> v;
    auto add = [&](const char* w) { v.push_back(lang_->token(w)); };
    auto add_random = [&](size_t n) {
      for (size_t k = 0; k < n; ++k) {
        Token z = token();
        if (z == lang_->token("qot")) z = lang_->token("up");
        v.push_back(z);
      }
    };
    switch (pick(3)) {
      case 0:  // qot R ret qot c<dp0> bsf R
        add("qot");
        add_random(1 + pick(8));
        if (coin(2)) add("ret");
        add("qot");
        v.push_back(lang_->token(std::string(1, 'c') + std::to_string(dp0)));
        add(coin(4) ? "bsjmp" : "bsf");
        add_random(pick(6));
        break;
      case 1:  // defnp R calltp R endnp R
        add("defnp");
        add_random(pick(4));
        add("calltp");
        add_random(pick(4));
        add("endnp");
        add_random(pick(6));
        break;
      default:  // c1 c1 def R ... then calls of the function: topf dof
        add("c1");
        add("c1");
        add("def");
        add_random(1 + pick(5));
        add("topf");
        add("dof");
        add_random(pick(6));
        break;
    }
    return v;
  }

  // One trial: a model with 0..2 random frozen programs, a random program, 1..3 nested marks.
  void trial(bool tape_code, Stats& st) {
    Model m(*lang_, x_.limits);
    std::vector<std::vector<Token>> found;
    for (size_t k = pick(3); k > 0; --k) found.push_back(tokens(1 + pick(6)));
    const size_t family = pick(2);
    const int64_t n = 1 + static_cast<int64_t>(pick(4));
    const int64_t dp0 = family == 0 ? 1 : 4;
    const std::vector<Token> prog = tape_code ? tape_code_program(dp0) : tokens(1 + pick(30));
    const Program program = m.setup_programs(found, prog);
    const Addr start = program.start;
    Addr qp = program.end;

    Tape tp = make_task_tape(m.limits, m.lang.max_token(), x_.families[family].domain, n);
    init_task_tape(tp, start, x_.initial_pattern(m.lang, family));
    const Tape initial = clone(tp);
    const uint64_t initial_hash = tp.hash();

    UndoLog log;
    log.next_epoch();
    const size_t mark0 = log.mark();
    Time t = 0;
    const Time limit = static_cast<Time>(coin(2) ? pick(25) : pick(3000));
    uint64_t steps = 0;
    TapeCodeSeen seen;

    // nested levels: run a slice, mark with a new epoch, run on (appending tokens at a request)
    struct Level {
      size_t mark;
      std::unique_ptr<Tape> snapshot;
      uint64_t hash;
    };
    std::vector<Level> levels;
    const int depth = 1 + static_cast<int>(pick(3));
    RunResult r{Stop::STEPS};
    for (int level = 0; level < depth; ++level) {
      if (level > 0) {
        if (r.stop == Stop::REQUEST) {
          for (size_t k = 1 + pick(5); k > 0; --k) m.set_code(++qp, token());
        } else if (r.stop != Stop::STEPS) {
          break;
        }
        log.next_epoch();
        levels.push_back({log.mark(), std::make_unique<Tape>(clone(tp)), tp.hash()});
        ++st.nested;
      }
      const int64_t slice = level + 1 < depth ? 1 + static_cast<int64_t>(pick(8))
                            : coin(2)         ? 1 + static_cast<int64_t>(pick(40))
                                              : INT64_MAX;
      r = run(m, qp, tp, log, t, limit, slice, steps, &seen);
      EXPECT_LE(t, limit);
    }
    ++st.runs;
    st.halts += r.stop == Stop::HALT;
    st.interrupts += r.stop == Stop::INTERRUPT;
    st.requests += r.stop == Stop::REQUEST;
    st.solved += r.stop == Stop::SOLVED;
    st.tape_code += seen.seen;

    for (size_t k = levels.size(); k-- > 0;) {
      log.undo_to(levels[k].mark);
      ASSERT_TRUE(tp.same_values(*levels[k].snapshot))
          << "level " << k + 1 << " of program " << m.lang.format(prog);
      ASSERT_EQ(tp.hash(), levels[k].hash);
    }
    log.undo_to(mark0);
    ASSERT_TRUE(tp.same_values(initial)) << "program " << m.lang.format(prog);
    ASSERT_EQ(tp.hash(), initial_hash);
    ASSERT_EQ(log.size(), 0u);
  }

 private:
  size_t pick(size_t n) { return std::uniform_int_distribution<size_t>(0, n - 1)(rng_); }
  bool coin(size_t n) { return pick(n) == 0; }

  std::mt19937_64 rng_;
  Experiment x_;
  std::unique_ptr<Language> lang_;
  std::vector<Token> useful_;
};

TEST(UndoProperty, RandomProgramsRestoreTheTape) {
  Stats st;
  for (uint64_t seed : {1u, 2u, 3u}) {
    RandomPrograms gen(seed);
    for (int k = 0; k < 3000; ++k) {
      gen.trial(false, st);
      if (HasFatalFailure()) return;
    }
  }
  std::printf("runs %d halts %d interrupts %d requests %d solved %d tape code %d nested %d\n",
              st.runs, st.halts, st.interrupts, st.requests, st.solved, st.tape_code, st.nested);
  // the trials must exercise every way a run ends, and nested marks
  EXPECT_EQ(st.runs, 9000);
  EXPECT_GT(st.halts, 1000);
  EXPECT_GT(st.interrupts, 500);
  EXPECT_GT(st.requests, 100);
  EXPECT_GT(st.solved, 10);
  EXPECT_GT(st.nested, 1500);
}

TEST(UndoProperty, ProgramsThatRunCodeOnTheTapeRestoreIt) {
  Stats st;
  for (uint64_t seed : {11u, 12u}) {
    RandomPrograms gen(seed);
    for (int k = 0; k < 1500; ++k) {
      gen.trial(true, st);
      if (HasFatalFailure()) return;
    }
  }
  std::printf("runs %d halts %d interrupts %d requests %d solved %d tape code %d nested %d\n",
              st.runs, st.halts, st.interrupts, st.requests, st.solved, st.tape_code, st.nested);
  EXPECT_EQ(st.runs, 3000);
  // a good share of them executed code that lives on ds (bsf/bsjmp/dof into quoted code)
  EXPECT_GT(st.tape_code, 600);
  EXPECT_GT(st.halts, 500);
  EXPECT_GT(st.interrupts, 300);
  EXPECT_GT(st.nested, 1000);
}

TEST(UndoProperty, PublishedSolverRestoresTheTape) {
  // a long run that solves: Hanoi n = 6 after the 1^n2^n programs
  Experiment x = load_experiment("hanoi");
  x.limits = small_limits();
  Model m(x.language(), x.limits);
  const Program h = m.setup_programs(
      {m.lang.parse("defnp 2toD grt c2 c2 endnp"), m.lang.parse("defnp c1 calltp c2 endnp")},
      m.lang.parse("c3 dec boostq defnp c4 calltp c3 c5 calltp endnp"));
  const Addr start = h.start, qp = h.end;
  const size_t family = x.family_of("hanoi");
  Tape tp = make_task_tape(m.limits, m.lang.max_token(), x.families[family].domain, 6);
  init_task_tape(tp, start, x.initial_pattern(m.lang, family));
  const Tape initial = clone(tp);
  UndoLog log;
  log.next_epoch();
  Time t = 0;
  uint64_t steps = 0;
  // in slices of 100 instructions, each with its own mark and epoch, like nested Try calls
  std::vector<std::pair<size_t, std::unique_ptr<Tape>>> marks;
  RunResult r{Stop::STEPS};
  while (r.stop == Stop::STEPS) {
    log.next_epoch();
    marks.emplace_back(log.mark(), std::make_unique<Tape>(clone(tp)));
    r = run(m, qp, tp, log, t, 1000000, 100, steps);
  }
  ASSERT_EQ(r.stop, Stop::SOLVED);
  EXPECT_EQ(tp.get(tp.dom0() + Hanoi::moves(tp)), 63);
  EXPECT_GT(marks.size(), 10u);
  for (size_t k = marks.size(); k-- > 0;) {
    log.undo_to(marks[k].first);
    ASSERT_TRUE(tp.same_values(*marks[k].second)) << k;
  }
  EXPECT_TRUE(tp.same_values(initial));
}

}  // namespace
}  // namespace oops::test
