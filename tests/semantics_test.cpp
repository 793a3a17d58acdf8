// The [semantics] choices (docs/fidelity.md): each alternative reading of an instruction or of
// the search changes exactly what it says, and the defaults are today's behaviour.
#include <gtest/gtest.h>

#include "domains/registry.hpp"
#include "rig.hpp"
#include "search/search.hpp"

namespace oops::test {
namespace {

Language language_with(const Semantics& sem) {
  std::vector<std::string> names = {"1toD", "2toD", "mvdsk", "xAD", "xSA"};
  for (const PrimitiveInfo& p : primitives()) names.push_back(p.name);
  return Language(names, {}, test_declarations(), all_domain_instructions(), sem);
}

struct Outcome {
  Stop stop;
  std::string reason;
  std::vector<Value> ds;
  Time t;
  Value cp;
};

Outcome run_with(const Semantics& sem, const std::string& program,
                 const std::vector<Value>& ds = {}, const Domain* domain = nullptr, int64_t n = 0) {
  Rig r(language_with(sem), program, domain, n);
  if (!ds.empty()) r.set_ds(ds);
  const RunResult res = r.run(1000);
  return {res.stop, res.reason ? res.reason : "", r.ds(), r.t, r.cp()};
}

TEST(Semantics, DefaultsAreTheLandedReadings) {
  const Semantics s;
  EXPECT_FALSE(s.first_operand_on_top);
  EXPECT_FALSE(s.rt0_nonpositive);
  EXPECT_FALSE(s.jumps_own_program);
  EXPECT_FALSE(s.ds_code_returns);
  EXPECT_EQ(s.call_cost, 1);
  EXPECT_TRUE(s.program_zero);
  EXPECT_FALSE(s.free_goal_tests);
  EXPECT_FALSE(s.oldq_self_halts);
  EXPECT_FALSE(s.oldq_returns_at_end);
  EXPECT_EQ(run_with(s, "c5 c2 sub").ds, (std::vector<Value>{3}));  // x - y, y on top
}

TEST(Semantics, OperandOrderOfTheOrderedBinaryOperations) {
  Semantics first;
  first.first_operand_on_top = true;
  const Semantics last;
  struct Case {
    const char* program;
    Value last_on_top, first_on_top;
  };
  // the top is the second constant pushed
  for (const Case& c : {Case{"c5 c2 sub", 3, -3}, Case{"c5 c2 div", 2, 0}, Case{"c2 c3 powr", 8, 9},
                        Case{"c2 c3 grt", 0, 1}, Case{"c3 c3 geq", 1, 1}, Case{"c2 c3 geq", 0, 1},
                        Case{"c2 c3 add", 5, 5}, Case{"c2 c3 mul", 6, 6}}) {
    EXPECT_EQ(run_with(last, c.program).ds, (std::vector<Value>{c.last_on_top})) << c.program;
    EXPECT_EQ(run_with(first, c.program).ds, (std::vector<Value>{c.first_on_top})) << c.program;
  }
  // the zero divisor is the operand the order makes the divisor
  EXPECT_EQ(run_with(last, "c0 c2 div").stop, Stop::REQUEST);          // 0 / 2
  EXPECT_EQ(run_with(first, "c0 c2 div").reason, "division by zero");  // 2 / 0
}

TEST(Semantics, Rt0ReturnsOnZeroOrOnNonpositive) {
  Semantics nonpositive;
  nonpositive.rt0_nonpositive = true;
  for (const Semantics& s : {Semantics{}, nonpositive}) {
    Rig r(language_with(s), "rt0");
    r.set_ds({-1});
    r.in_frame(0, -1, r.qp + 1);
    r.run(100);
    EXPECT_EQ(r.cp(), s.rt0_nonpositive ? 0 : 1) << "rt0(-1) returns only if x <= 0 counts";
    EXPECT_TRUE(r.ds().empty());
  }
}

TEST(Semantics, JumpsIntoOtherCodeOnlyWhereAllowed) {
  Semantics own;
  own.jumps_own_program = true;
  // address 1 is the declared defnp, not the program under test
  Rig any(language_with(Semantics{}), "c1 pip");
  EXPECT_EQ(any.run(100, 2).stop, Stop::STEPS);
  EXPECT_EQ(any.ip(), 1);
  EXPECT_EQ(run_with(own, "c1 pip").reason, "pip: target outside the code");
  EXPECT_EQ(run_with(own, "c1 c1 jmp1").reason, "jmp1: target outside the code");
  // a false condition never jumps, so its target is not checked
  EXPECT_EQ(run_with(own, "c1 c0 jmp1").stop, Stop::REQUEST);
  // a target within the program under test (it starts after the declared code) is allowed
  Rig jump(language_with(own), "pip");
  const Addr start = jump.start;
  jump.set_ds({start});
  EXPECT_EQ(jump.run(3, 1).stop, Stop::STEPS);
  EXPECT_EQ(jump.ip(), start);
}

TEST(Semantics, CodeOnTheDataStackThatRunsPastItsTop) {
  Semantics returns;
  returns.ds_code_returns = true;
  for (const Semantics& s : {Semantics{}, returns}) {
    Rig r(language_with(s), "c1 bsf");
    // ds = [9, dec]: bsf(1) runs the cell above ds[1]; dec decrements that very cell, then the
    // code has run past the top of ds
    r.set_ds({9, r.tok("dec")});
    const RunResult res = r.run(100);
    if (s.ds_code_returns) {
      EXPECT_EQ(res.stop, Stop::REQUEST) << "returned to the program, which ends";
      EXPECT_EQ(r.cp(), 0);
      EXPECT_EQ(r.t, 1 + 1 + 1 + 1);  // c1, bsf, dec, the implicit ret
    } else {
      EXPECT_EQ(res.stop, Stop::HALT);
      EXPECT_STREQ(res.reason, "ip outside the data stack");
    }
    EXPECT_EQ(r.ds(), (std::vector<Value>{9, r.tok("dec") - 1}));
  }
}

TEST(Semantics, CostOfADeclaredProgramsCallToken) {
  Semantics free_call;
  free_call.call_cost = 0;
  const Outcome a = run_with(Semantics{}, "c1 c2 TESTEXP"),
                b = run_with(free_call, "c1 c2 TESTEXP");
  EXPECT_EQ(a.ds, (std::vector<Value>{36 * 49}));  // [6x(4y - 1)]^2 with x = 1, y = 2
  EXPECT_EQ(b.ds, a.ds);
  EXPECT_EQ(a.t, b.t + 1);
}

TEST(Semantics, ProgramZeroIsTheProgramUnderTestOrNone) {
  Semantics none;
  none.program_zero = false;
  const Outcome g = run_with(Semantics{}, "c0 getq");
  ASSERT_EQ(g.stop, Stop::REQUEST);
  EXPECT_EQ(g.ds.size(), 2u) << "getq(0) pushed the running program, c0 getq";
  EXPECT_EQ(run_with(none, "c0 getq").reason, "getq: no such program");
  EXPECT_EQ(run_with(none, "c0 boostq").reason, "boostq: no such program");
  EXPECT_EQ(run_with(none, "c0 oldq").reason, "oldq: no such program");
}

// q^1 = c5 is frozen just before the program under test, so a called q^1 that runs on past its
// end runs into the caller's own code.
TEST(Semantics, ACalledProgramRunsOnOrReturnsAtItsFrozenEnd) {
  Semantics returns;
  returns.oldq_returns_at_end = true;
  Rig on(language_with(Semantics{}), "c1 oldq c7", nullptr, 0, {"c5"});
  RunResult r = on.run(1000);
  EXPECT_EQ(r.stop, Stop::HALT) << "c5 c1 oldq c5 c1 oldq ...: it calls itself";
  EXPECT_STREQ(r.reason, "call stack overflow");
  Rig back(language_with(returns), "c1 oldq c7", nullptr, 0, {"c5"});
  r = back.run(1000);
  EXPECT_EQ(r.stop, Stop::REQUEST);
  EXPECT_EQ(back.ds(), (std::vector<Value>{5, 7}));
  EXPECT_EQ(back.cp(), 0);
  EXPECT_EQ(back.t, 1 + 1 + 1 + 1 + 1);  // c1, oldq, c5, the implicit ret, c7
  // a declared program's call is not an oldq call: it runs on as before
  EXPECT_EQ(run_with(returns, "c1 c2 TESTEXP").ds, run_with(Semantics{}, "c1 c2 TESTEXP").ds);
  // oldq(0), the program under test, ends where the code ends: the search asks for a token
  Rig zero(language_with(returns), "c0 oldq", nullptr, 0, {"c5"});
  r = zero.run(1000);
  EXPECT_EQ(r.stop, Stop::HALT) << "c0 oldq c0 oldq ...";
  EXPECT_STREQ(r.reason, "call stack overflow");
}

// A prolongation of q^1 = c5: the program under test starts where q^1 does.
TEST(Semantics, OldqOfTheProgramUnderTestCallsOrHalts) {
  Semantics halts;
  halts.oldq_self_halts = true;
  for (const char* suffix : {"c1 oldq", "c0 oldq"}) {
    for (const Semantics& s : {Semantics{}, halts}) {
      Rig r(language_with(s), suffix, nullptr, 0, {"c5"});
      r.m.running_start = r.m.discovered.at(0).start;
      r.tp->init_set(r.tp->cs0(), r.m.running_start);  // the main frame runs q^1, then the suffix
      const RunResult res = r.run(1000);
      EXPECT_EQ(res.stop, Stop::HALT) << suffix;
      EXPECT_STREQ(res.reason,
                   s.oldq_self_halts ? "oldq: the program under test" : "call stack overflow")
          << suffix;
    }
  }
  // another program is called as before
  Rig other(language_with(halts), "c1 oldq", nullptr, 0, {"c5"});
  const RunResult res = other.run(1000);
  EXPECT_EQ(res.stop, Stop::HALT) << "q^1 is not under test: c5 runs on into c1 oldq";
  EXPECT_STREQ(res.reason, "call stack overflow");
}

TEST(Semantics, GoalTestsChargedOrFree) {
  Semantics free_tests;
  free_tests.free_goal_tests = true;
  const Outcome charged = run_with(Semantics{}, "1toD 2toD", {}, &Symmetry::instance(), 1);
  const Outcome free = run_with(free_tests, "1toD 2toD", {}, &Symmetry::instance(), 1);
  ASSERT_EQ(charged.stop, Stop::SOLVED);
  ASSERT_EQ(free.stop, Stop::SOLVED);
  EXPECT_EQ(free.t, 2);
  EXPECT_EQ(charged.t, 2 + 1 + 2);  // the tests read 1 cell of Ds, then 2
}

// Hanoi's loop folds its goal test's constant cost into each instruction's charge; under free
// goal tests run() takes the loop that charges none.
TEST(Semantics, HanoiGoalTestsChargedOrFree) {
  Semantics free_tests;
  free_tests.free_goal_tests = true;
  const std::string swap_twice_then_move = "xSA xSA mvdsk";  // one disk: S -> D solves it
  const Outcome charged = run_with(Semantics{}, swap_twice_then_move, {}, &Hanoi::instance(), 1);
  const Outcome free = run_with(free_tests, swap_twice_then_move, {}, &Hanoi::instance(), 1);
  ASSERT_EQ(charged.stop, Stop::SOLVED);
  ASSERT_EQ(free.stop, Stop::SOLVED);
  EXPECT_EQ(free.t, 3);
  EXPECT_EQ(charged.t, 3 + 3);
}

// The folded charge: an instruction that fits while the goal test after it does not runs, and the
// run ends there, interrupted; the next run tests the goal after its first instruction.
TEST(Semantics, HanoiGoalTestThatDoesNotFitEndsTheRunAfterItsInstruction) {
  Rig r(language_with(Semantics{}), "xSA xSA mvdsk xSA xSA", &Hanoi::instance(), 1);
  RunResult res = r.run(5);  // xSA, test, xSA, test, mvdsk: its test would be the 6th unit
  EXPECT_EQ(res.stop, Stop::INTERRUPT);
  EXPECT_EQ(r.t, 5);
  EXPECT_EQ(r.steps, 3u);
  res = r.run(5);
  EXPECT_EQ(res.stop, Stop::INTERRUPT) << "no time for the next instruction";
  EXPECT_EQ(r.steps, 3u);
  res = r.run(100);
  EXPECT_EQ(res.stop, Stop::SOLVED) << "solved by mvdsk, tested after the next xSA";
  EXPECT_EQ(r.t, 5 + 2);
  EXPECT_EQ(r.steps, 4u);
}

// The folded charge takes an instruction's goal test with its cost; an instruction that halts
// after its charge (powr's overflow is found once the multiplications are paid for) has no test,
// so the run is charged the instructions and the tests before it, and powr's own cost.
TEST(Semantics, HanoiHaltAfterTheChargeIsChargedNoGoalTest) {
  Rig r(language_with(Semantics{}), "c9 c9 mul c9 mul c9 powr", &Hanoi::instance(), 1);
  const RunResult res = r.run(1000);  // 729^9 overflows
  ASSERT_EQ(res.stop, Stop::HALT);
  EXPECT_STREQ(res.reason, "arithmetic overflow");
  EXPECT_EQ(r.steps, 7u);
  EXPECT_EQ(r.t, 6 * (1 + 1) + 9);
}

TEST(Semantics, FirstTaskFreshOrBothHalves) {
  const std::string toy =
      "name = \"toy\"\n[language]\ninstructions = [\"1toD\", \"2toD\"]\n"
      "[[tasks]]\ndomain = \"symmetry\"\ninstances = [1, 1]\n";
  const Experiment fresh = parse_experiment(toy, "toy");
  const Experiment both =
      parse_experiment(toy + "[semantics]\nfirst_task = \"both halves\"\n", "toy");
  EXPECT_FALSE(fresh.search.prolong_before_first);
  EXPECT_TRUE(both.search.prolong_before_first);
  Searcher a(fresh), b(both);
  const TaskResult ra = a.solve_next(), rb = b.solve_next();
  EXPECT_EQ(ra.search, "fresh");
  EXPECT_EQ(rb.search, "prolongation");  // the same program, found by the half that runs first
  EXPECT_EQ(a.model().lang.format(ra.program), b.model().lang.format(rb.program));
  EXPECT_EQ(ra.T, rb.T);
  EXPECT_LT(ra.stats.tests, rb.stats.tests);
}

TEST(Semantics, ExperimentFileSetsEveryChoice) {
  const std::string text =
      "name = \"t\"\n[language]\ninstructions = [\"c1\"]\n"
      "[semantics]\noperands = \"first on top\"\nrt0 = \"nonpositive\"\njumps = \"own program\"\n"
      "ds_code_end = \"return\"\ncall_cost = 0\nprogram_zero = \"none\"\ngoal_tests = \"free\"\n"
      "oldq_self = \"halts\"\noldq_end = \"returns\"\n"
      "[[tasks]]\ndomain = \"symmetry\"\ninstances = [1, 1]\n";
  const Experiment x = parse_experiment(text, "inline");
  const Language lang = x.language();
  const Semantics& s = lang.semantics();
  EXPECT_TRUE(s.first_operand_on_top);
  EXPECT_TRUE(s.rt0_nonpositive);
  EXPECT_TRUE(s.jumps_own_program);
  EXPECT_TRUE(s.ds_code_returns);
  EXPECT_EQ(s.call_cost, 0);
  EXPECT_FALSE(s.program_zero);
  EXPECT_TRUE(s.free_goal_tests);
  EXPECT_TRUE(s.oldq_self_halts);
  EXPECT_TRUE(s.oldq_returns_at_end);
  // the string spelling of a number works too
  const Experiment spelled =
      parse_experiment(text.substr(0, text.find("call_cost")) + "call_cost = \"1\"\n" +
                           text.substr(text.find("program_zero")),
                       "inline");
  EXPECT_EQ(spelled.language().semantics().call_cost, 1);
}

}  // namespace
}  // namespace oops::test
