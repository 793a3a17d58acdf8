// The snake robot domain (docs/semantics.md, "The snake"): the MuJoCo model, ApplyForces and its
// time, undo of the world, tumbling, the paper's Table 1 and the first task of the search.
#include "domains/snake/snake.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "domains/registry.hpp"
#include "machine/exec.hpp"
#include "machine/interpreter.hpp"
#include "run/analysis/exec.hpp"
#include "run/rundir/summary.hpp"
#include "search/search.hpp"

namespace oops {
namespace {

using snake::End;
using snake::World;

bool bitwise_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// The snake experiment, optionally with other domain options (e.g. the memo off).
Experiment snake_experiment(const nlohmann::json& options = nlohmann::json::object()) {
  Experiment x = load_experiment("snake");
  if (!options.empty()) {
    nlohmann::json o = x.families[0].options;
    for (auto& [k, v] : options.items()) o[k] = v;
    x.families[0].configured = Snake::instance().configure(o, "");
    x.families[0].domain = x.families[0].configured.get();
    x.families[0].options = o;
  }
  return x;
}

const Snake& snake_of(const Experiment& x) {
  return dynamic_cast<const Snake&>(*x.families[0].domain);
}

// A model whose code is `program` at a_frozen+1, and a task tape (instance n) holding `inputs` on
// ds.
struct Bench {
  Experiment x;
  Model m;
  Addr start, qp;
  Tape tp;
  UndoLog log;
  Bench(const Experiment& ex, const std::string& program, std::vector<Value> inputs,
        int64_t n = 100000)
      : x(ex),
        m(x.language(), x.limits),
        start(m.a_frozen + 1),
        qp(0),
        tp(make_task_tape(m.limits, m.lang.max_token(), x.families[0].domain, n)) {
    qp = m.setup_programs({}, m.lang.parse(program)).end;
    init_task_tape(tp, start, x.initial_pattern(m.lang, 0));
    for (size_t k = 0; k < inputs.size(); ++k)
      tp.init_set(tp.ds0() + 1 + static_cast<int64_t>(k), inputs[k]);
    tp.init_set(Tape::DP, static_cast<Value>(inputs.size()));
  }
  World& world() { return dynamic_cast<World&>(*tp.world); }
  // Other inputs on ds, between runs (the tape at its initial state otherwise).
  void set_inputs(const std::vector<Value>& inputs) {
    for (size_t k = 0; k < inputs.size(); ++k)
      tp.init_set(tp.ds0() + 1 + static_cast<int64_t>(k), inputs[k]);
    tp.init_set(Tape::DP, static_cast<Value>(inputs.size()));
  }
  RunResult run_until(Time limit, Time* t) {
    uint64_t steps = 0;
    return run(m, qp, tp, log, *t, limit, INT64_MAX, steps);
  }
};

// Simulates holding `torques` on a fresh world until it ends; returns the end and the steps.
std::pair<End, int64_t> simulate_fresh(const Snake& s, const std::vector<double>& torques) {
  World w(std::shared_ptr<const snake::Robot>(&s.robot(), [](const snake::Robot*) {}),
          s.config().physics);
  w.hold(torques);
  const End e = w.simulate(INT64_MAX);
  return {e, w.held_steps()};
}

TEST(SnakeModel, LoadsAndLandsUpright) {
  for (const auto& [name, hinges, nose_x] :
       {std::tuple{"snake3", 2, 14.0}, std::tuple{"snake4", 3, 19.0}}) {
    auto robot = snake::Robot::load(find_model(name));
    EXPECT_EQ(robot->hinges(), hinges) << name;
    EXPECT_DOUBLE_EQ(robot->timestep(), 0.005);
    World w(robot, snake::Physics{});
    // landed: the nose tip on the ground where it was released (x, y), upright, at rest
    EXPECT_NEAR(w.landed_position()[0], nose_x, 0.01) << name;
    EXPECT_NEAR(w.landed_position()[1], 0.0, 0.01) << name;
    EXPECT_NEAR(w.landed_position()[2], 0.15, 0.01) << name;
    EXPECT_LT(w.tilt_deg(), 1.0) << name;
    EXPECT_EQ(w.walk(), 0.0);
  }
  EXPECT_THROW(find_model("no-such-snake"), Error);
}

// Models that cannot be used are reported, not fatal (MuJoCo's own handler would wait for Enter).
TEST(SnakeModel, BadModelsAreErrors) {
  const std::string dir = testing::TempDir();
  auto write = [&](const std::string& name, const std::string& xml) {
    const std::string path = dir + "/" + name;
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs(xml.c_str(), f);
    std::fclose(f);
    return path;
  };
  EXPECT_THROW(snake::Robot::load(write("broken.xml", "<mujoco><worldbody><body>")), Error);
  // no nose site
  EXPECT_THROW(snake::Robot::load(write("noseless.xml", R"(<mujoco><worldbody><body><freejoint/>
      <geom type="box" size="1 1 1"/><body pos="2 0 0"><joint name="h" type="hinge"/>
      <geom type="box" size="1 1 1"/></body></body></worldbody>
      <actuator><motor joint="h"/></actuator></mujoco>)")),
               Error);
  // a snake that cannot land upright: a box standing on its narrow edge topples
  auto robot = snake::Robot::load(write("topples.xml", R"(<mujoco><option timestep="0.005"/>
      <worldbody><geom type="plane" size="0 0 1"/>
      <body pos="0 0 3" euler="80 0 0"><freejoint/><geom type="box" size="2 0.05 2"/>
      <body pos="2.5 0 0"><joint name="h" type="hinge" axis="0 -1 0"/><geom type="box" size="0.5 0.05 0.5"/>
      <site name="nose" pos="0.5 0 0"/></body></body></worldbody>
      <actuator><motor joint="h"/></actuator></mujoco>)"));
  try {
    World w(robot, snake::Physics{});
    ADD_FAILURE() << "landed upright";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("does not land upright"), std::string::npos) << e.what();
  }
}

TEST(SnakeModel, ExperimentOptions) {
  EXPECT_THROW(Snake::instance().configure({{"wings", 2}}, ""), Error);
  EXPECT_THROW(Snake::instance().configure({{"k", -1}}, ""), Error);
  EXPECT_THROW(Snake::instance().configure({{"model", "no-such-snake"}}, ""), Error);
  Experiment x = snake_experiment();
  const Snake& s = snake_of(x);
  EXPECT_EQ(s.config().k, 100);
  EXPECT_EQ(s.config().V, 10000);
  EXPECT_EQ(s.robot().hinges(), 2);
  // the 84-token layout with the paper's pinned opcodes
  Language L = x.language();
  EXPECT_EQ(L.n_tokens(), 84);
  EXPECT_EQ(L.max_token(), 85);
  const std::pair<const char*, Token> pins[] = {
      {"ApplyForces", 1}, {"intpf", 31}, {"topf", 33}, {"dof", 34}, {"ret", 37},   {"neg", 39},
      {"jmp1", 46},       {"cpn", 49},   {"c6", 74},   {"qot", 82}, {"calltp", 85}};
  for (const auto& [name, z] : pins) EXPECT_EQ(L.token(name), z) << name;
}

// The adaptive task sequence: 2 * (1 m + d_best) in mm, ending once 100 m are passed.
TEST(SnakeModel, NextTask) {
  const Snake& s = Snake::instance();
  EXPECT_EQ(s.next_instance(2000, {{"reached_m", 4.737334}}), 11474);
  EXPECT_EQ(s.next_instance(2000, {{"reached_m", 2.0}}), 6000);
  EXPECT_EQ(s.next_instance(62000, {{"reached_m", 99.999999}}), 201998);
  EXPECT_EQ(s.next_instance(126000, {{"reached_m", 100.0}}), 0);
}

// ApplyForces holds the torques until the snake is at rest and costs 1 + ceil(steps * k / V).
TEST(ApplyForces, ComesToRestAndIsChargedAsDocumented) {
  for (int memo : {0, 1000}) {
    Experiment x = snake_experiment({{"memo", memo}});
    const Snake& s = snake_of(x);
    const auto [end, steps] = simulate_fresh(s, {49, 31});
    ASSERT_EQ(end, End::REST);
    EXPECT_GT(steps, 200);
    EXPECT_LT(steps, 4000);
    Bench b(x, "ApplyForces", {31, 49});  // 49 on top drives hinge 1
    Time t = 0;
    RunResult r = b.run_until(1000, &t);
    EXPECT_EQ(r.stop, Stop::REQUEST);
    EXPECT_EQ(t, 1 + (steps * 100 + 9999) / 10000) << "memo " << memo;
    EXPECT_EQ(b.tp.dp(), 0);
    // at rest: every velocity below the threshold; the result is recorded in the domain cells
    std::vector<double> st = b.world().state();
    const int nq = 9, nv = 8;
    for (int i = 0; i < nv; ++i) EXPECT_LT(std::fabs(st[1 + nq + i]), 3e-4);
    nlohmann::json res = s.results(b.tp);
    EXPECT_EQ(res["applyforces"], 1);
    EXPECT_NEAR(res["reached_m"].get<double>(), b.world().walk(), 1e-6);
    EXPECT_GT(res["reached_m"].get<double>(), 2.0);  // the snake paper's first walk
    // motor 1's gear is -1: the same sign folds hinge 1 concave-down and hinge 2 concave-up, a Z,
    // each to its 120 degree limit
    EXPECT_LT(st[1 + 7], -1.5);
    EXPECT_GT(st[1 + 8], 1.5);
  }
}

// With B units left after its token, ApplyForces simulates exactly the steps that fit into B
// (ceil(steps * k / V) <= B), charges them and interrupts: the prefix's time ends at its limit.
TEST(ApplyForces, InterruptedExactlyAtTheBudget) {
  for (int memo : {0, 1000}) {
    Experiment x = snake_experiment({{"memo", memo}});
    const auto [end, steps] = simulate_fresh(snake_of(x), {49, 31});
    const Time full = 1 + (steps * 100 + 9999) / 10000;
    for (Time limit = 0; limit < full; ++limit) {
      Bench b(x, "ApplyForces", {31, 49});
      Time t = 0;
      RunResult r = b.run_until(limit, &t);
      EXPECT_EQ(r.stop, Stop::INTERRUPT) << limit;
      EXPECT_EQ(t, limit) << "memo " << memo;
      if (limit >= 1) {
        EXPECT_EQ(b.world().held_steps(), (limit - 1) * 100) << "memo " << memo;
      }
    }
    Bench b(x, "ApplyForces", {31, 49});
    Time t = 0;
    EXPECT_EQ(b.run_until(full, &t).stop, Stop::REQUEST);
    EXPECT_EQ(t, full);
  }
}

// A search told to stop does not wait for a hold to end: ApplyForces returns after the slice of
// physics steps it is in (its result is discarded with the stopped phase).
TEST(ApplyForces, AStopEndsAHoldEarly) {
  Experiment x = snake_experiment({{"memo", 0}});
  const auto [end, steps] = simulate_fresh(snake_of(x), {49, 31});
  ASSERT_GT(steps, 300);
  std::atomic<bool> stop{true};
  t_search_stop = &stop;
  Bench b(x, "ApplyForces", {31, 49});
  Time t = 0;
  const RunResult r = b.run_until(100000, &t);
  t_search_stop = nullptr;
  EXPECT_EQ(r.stop, Stop::INTERRUPT);
  EXPECT_LT(b.world().held_steps(), steps);
  EXPECT_LE(b.world().held_steps(), 256) << "one slice";
  // not told to stop, the same hold runs to rest
  Bench c(x, "ApplyForces", {31, 49});
  EXPECT_EQ(c.run_until(100000, &t).stop, Stop::REQUEST);
  EXPECT_EQ(c.world().held_steps(), steps);
}

// The world is one undoable cell: restore brings back the saved state bitwise, and a run that was
// interrupted and undone continues exactly like one that never was.
TEST(ApplyForces, WorldRestoreIsBitwise) {
  for (int memo : {0, 1000}) {
    Experiment x = snake_experiment({{"memo", memo}});
    const std::string prog = "ApplyForces ApplyForces";
    const std::vector<Value> inputs = {33, -34, 31, 49};  // (49, 31) then (-34, 33)

    Bench ref(x, prog, inputs);
    Time t = 0;
    ASSERT_EQ(ref.run_until(100000, &t).stop, Stop::REQUEST);
    const std::vector<double> want = ref.world().state();
    const Time want_t = t;

    Bench b(x, prog, inputs);
    const std::vector<double> landed = b.world().state();
    const uint64_t hash0 = b.tp.hash();
    for (Time limit : {Time{5}, Time{12}, Time{15}}) {
      b.log.next_epoch();
      const size_t mark = b.log.mark();
      Time ti = 0;
      EXPECT_EQ(b.run_until(limit, &ti).stop, Stop::INTERRUPT);
      b.log.undo_to(mark);
      EXPECT_TRUE(bitwise_equal(b.world().state(), landed)) << limit;
      EXPECT_EQ(b.tp.hash(), hash0);
      EXPECT_EQ(b.world().snapshots(), 0u);
    }
    b.log.next_epoch();
    Time tb = 0;
    ASSERT_EQ(b.run_until(100000, &tb).stop, Stop::REQUEST);
    EXPECT_TRUE(bitwise_equal(b.world().state(), want)) << "memo " << memo;
    EXPECT_EQ(tb, want_t);
    EXPECT_EQ(snake_of(x).results(b.tp), snake_of(x).results(ref.tp));
  }
  // and at the level of the world: a detour between snapshot and restore leaves no trace
  Experiment x = snake_experiment({{"memo", 0}});
  const Snake& s = snake_of(x);
  auto robot = std::shared_ptr<const snake::Robot>(&s.robot(), [](const snake::Robot*) {});
  World a(robot, s.config().physics), c(robot, s.config().physics);
  a.hold({49, 31});
  c.hold({49, 31});
  a.simulate(300);
  c.simulate(300);
  const std::vector<double> mid = a.state();
  const uint64_t h = a.snapshot();
  a.hold({-100, 70});
  a.simulate(500);
  a.restore(h);
  EXPECT_TRUE(bitwise_equal(a.state(), mid));
  a.hold({-34, 33});
  c.hold({-34, 33});
  EXPECT_EQ(a.simulate(INT64_MAX), c.simulate(INT64_MAX));
  EXPECT_EQ(a.held_steps(), c.held_steps());
  EXPECT_TRUE(bitwise_equal(a.state(), c.state()));
}

// A violent move tips the snake over onto its side: a halt of the prefix.
TEST(ApplyForces, TumblingHalts) {
  Experiment x = snake_experiment();
  Bench b(x, "ApplyForces", {-100, -100});  // hinge 1 +100 N m (its gear is -1), hinge 2 -100
  Time t = 0;
  RunResult r = b.run_until(100000, &t);
  ASSERT_EQ(r.stop, Stop::HALT);
  EXPECT_STREQ(r.reason, "ApplyForces: the robot tumbled");
  EXPECT_GT(b.world().tilt_deg(), 40.0);
  // torques beyond the motors' range are clamped to it: 1000 acts like 100
  Bench c(x, "ApplyForces", {-1000, -1000});
  Time tc = 0;
  EXPECT_EQ(c.run_until(100000, &tc).stop, Stop::HALT);
  EXPECT_EQ(tc, t);
  // one torque per hinge: snake3 needs two values on ds, snake4 three
  Bench d(x, "ApplyForces", {49});
  Time td = 0;
  EXPECT_EQ(d.run_until(100000, &td).stop, Stop::HALT);
  Experiment x4 = snake_experiment({{"model", "snake4"}});
  Bench e(x4, "ApplyForces", {0, 31, 49});
  Time te = 0;
  EXPECT_EQ(e.run_until(100000, &te).stop, Stop::REQUEST);
  EXPECT_EQ(e.tp.dp(), 0);
}

// The paper's Table 1: opcodes and data stacks (top first) of the published program, including
// the jump 41 -> 34 to the address named by DOF's opcode.
struct Row {
  Addr ip;
  Token oc;
  std::vector<Value> ds;  // top first
};

class Recorder : public TraceSink {
 public:
  void step(const Model& /*m*/, const Tape& tp, Addr ip, Token z) override {
    std::vector<Value> ds = tp.ds_values();
    rows.push_back({ip, z, std::vector<Value>(ds.rbegin(), ds.rend())});
  }
  std::vector<Row> rows;
};

TEST(SnakeTrace, ReproducesTable1) {
  Experiment x = snake_experiment();
  const std::vector<Row> table = {{38, 85, {}},
                                  {15, 82, {}},
                                  {16, 33, {}},
                                  {17, 34, {33}},
                                  {18, 31, {34, 33}},
                                  {19, 49, {31, 34, 33}},
                                  {20, 82, {49, 31, 34, 33}},
                                  {21, 37, {49, 31, 34, 33}},
                                  {39, 1, {49, 31, 34, 33}},
                                  {40, 74, {34, 33}},
                                  {41, 46, {6, 34, 33}},
                                  {34, 85, {33}},
                                  // the table's right half
                                  {15, 82, {33}},
                                  {16, 33, {33}},
                                  {17, 34, {33, 33}},
                                  {18, 31, {34, 33, 33}},
                                  {19, 49, {31, 34, 33, 33}},
                                  {20, 82, {49, 31, 34, 33, 33}},
                                  {21, 37, {49, 31, 34, 33, 33}},
                                  {35, 1, {49, 31, 34, 33, 33}},
                                  {36, 39, {34, 33, 33}},
                                  {37, 1, {-34, 33, 33}},
                                  {38, 85, {33}},
                                  {15, 82, {33}}};
  const std::vector<std::string> programs =
      split_programs("calltp ApplyForces neg ApplyForces | calltp ApplyForces c6 jmp1");
  Recorder rec;
  ExecOutcome o = execute_programs(x, programs, 0, 100000, 60, &rec);
  EXPECT_EQ(o.start, 38);
  ASSERT_GE(rec.rows.size(), table.size());
  for (size_t k = 0; k < table.size(); ++k) {
    EXPECT_EQ(rec.rows[k].ip, table[k].ip) << "row " << k;
    EXPECT_EQ(rec.rows[k].oc, table[k].oc) << "row " << k;
    EXPECT_EQ(rec.rows[k].ds, table[k].ds) << "row " << k;
  }
  // the printed trace shows the nose after each ApplyForces
  std::FILE* f = std::tmpfile();
  TableTrace tt(f);
  execute_programs(x, programs, 0, 100000, 60, &tt);
  std::rewind(f);
  char line[512];
  int applies = 0, notes = 0;
  bool after_apply = false;
  while (std::fgets(line, sizeof line, f)) {
    const bool note = std::strstr(line, "-> nose at (") != nullptr;
    if (after_apply) {
      EXPECT_TRUE(note) << line;
    }
    notes += note;
    after_apply = std::strstr(line, "APPLYFORCES") != nullptr;
    applies += after_apply;
  }
  std::fclose(f);
  EXPECT_GE(applies, 3);
  EXPECT_EQ(notes, applies);
}

// The first task of the search (2 m) is solved as in the paper: `calltp ApplyForces` at T = 2^18.
TEST(SnakeSearch, FirstTaskAsInThePaper) {
  Experiment x = snake_experiment();
  Searcher s(x);
  TaskResult r = s.solve_next();
  ASSERT_TRUE(r.solved);
  EXPECT_EQ(r.T, Time{1} << 18);
  EXPECT_EQ(s.model().lang.format(r.program), "calltp ApplyForces");
  EXPECT_EQ(r.start, 34);
  EXPECT_EQ(r.results["required_m"], 2.0);
  EXPECT_GT(r.results["reached_m"].get<double>(), 2.0);
  EXPECT_EQ(r.results["applyforces"], 1);
  // the next task asks for twice (1 m + the walk)
  ASSERT_EQ(s.task_count(), 2u);
  EXPECT_FALSE(s.finished());
}

// The summary without wall times and without the recorded domain options (the memo's size is one).
std::string without_wall_times(nlohmann::json j) {
  for (auto& t : j["tasks"]) t.erase("wall_s");
  j["totals"].erase("wall_s");
  j["experiment"].erase("options");
  return j.dump();
}

// The outcome of running a Bench's program within `limit` units, then undone as Try undoes it.
struct Outcome {
  Stop stop;
  Time t;
  uint64_t tape_hash;
  int64_t held_steps;
  std::vector<double> state;  // the world's state, unless the memo cut the simulation short
  bool operator==(const Outcome& o) const {
    return stop == o.stop && t == o.t && tape_hash == o.tape_hash && held_steps == o.held_steps &&
           (state.empty() || o.state.empty() || bitwise_equal(state, o.state));
  }
};

// The snake experiment with small stacks: tapes that are quick to make and to hash.
Experiment small_snake(int64_t memo) {
  Experiment x = snake_experiment({{"memo", memo}});
  x.limits = {64, 64, 16, 16, 4};
  return x;
}

Outcome run_and_undo(Bench& b, Time limit) {
  b.log.next_epoch();
  const size_t mark = b.log.mark();
  const uint64_t before = b.tp.hash();
  Time t = 0;
  const RunResult r = b.run_until(limit, &t);
  Outcome o{r.stop, t, b.tp.hash(), b.world().held_steps(), {}};
  if (!b.world().cut_short()) o.state = b.world().state();
  b.log.undo_to(mark);
  EXPECT_EQ(b.tp.hash(), before);
  EXPECT_FALSE(b.world().cut_short());
  return o;
}

std::string describe(const Outcome& o) {
  return std::string(stop_name(o.stop)) + " t=" + std::to_string(o.t) +
         " steps=" + std::to_string(o.held_steps);
}

// An entry recorded for a hold that its budget cut short is a prefix of the simulation only: a
// later, larger budget continues it, and a smaller one stops where the uncached simulation stops.
// Budgets that grow, shrink and alternate meet entries of every kind; each outcome (time, tape,
// steps, and the world's state bitwise) equals that of the same run without the cache.
TEST(PhysicsCache, EntriesCutShortByTheBudgetNeverPoisonALargerOne) {
  Experiment plain = small_snake(0);
  Experiment cached = small_snake(1000);
  const std::string prog = "ApplyForces ApplyForces";
  const std::vector<Value> inputs = {33, -34, 31, 49};  // (49, 31) then (-34, 33)
  Bench ref(plain, prog, inputs), b(cached, prog, inputs);
  const Time limits[] = {2, 5, 3, 9, 100000, 4, 12, 7, 100000, 1, 15, 11, 6, 100000, 13};
  int interrupted = 0, finished = 0;
  for (Time limit : limits) {
    const Outcome want = run_and_undo(ref, limit);
    const Outcome got = run_and_undo(b, limit);
    EXPECT_TRUE(got == want) << "limit " << limit << ": " << describe(got) << ", uncached "
                             << describe(want);
    interrupted += want.stop == Stop::INTERRUPT;
    finished += want.stop == Stop::REQUEST;
  }
  EXPECT_GE(interrupted, 10);
  EXPECT_EQ(finished, 3);
  // the cache was used: partial entries were continued and finished ones replayed
  const snake::Memo::Stats st = snake_of(cached).memo()->stats();
  EXPECT_GT(st.hits, 10u);
  EXPECT_GT(st.steps_saved, 1000u);
  EXPECT_EQ(st.entries, 2u);  // one per distinct hold
}

// A hold that the cache knows to run past the budget is not simulated: held_steps() is the
// budget's, the state there is unknown, and the world refuses to be used until it is restored.
TEST(PhysicsCache, AWorldCutShortRefusesToBeReadUntilRestored) {
  Experiment x = snake_experiment({{"memo", 100}});
  const Snake& s = snake_of(x);
  std::unique_ptr<Restorable> r = s.make_world(2000);
  World& w = dynamic_cast<World&>(*r);
  const std::vector<double> landed = w.state();
  const uint64_t h = w.snapshot();
  w.hold({49, 31});
  const End e = w.advance(INT64_MAX, INT64_MAX);
  ASSERT_EQ(e, End::REST);
  const int64_t steps = w.held_steps();
  const std::vector<double> rest = w.state();
  w.restore(h);
  EXPECT_TRUE(bitwise_equal(w.state(), landed));

  const uint64_t h2 = w.snapshot();
  w.hold({49, 31});
  EXPECT_EQ(w.advance(steps / 2, steps / 2), End::BUDGET);
  EXPECT_EQ(w.held_steps(), steps / 2);
  EXPECT_TRUE(w.cut_short());
  EXPECT_THROW(w.position(), Error);
  EXPECT_THROW(w.hold({0, 0}), Error);
  EXPECT_THROW(w.simulate(1), Error);
  w.restore(h2);
  EXPECT_FALSE(w.cut_short());
  w.hold({49, 31});
  EXPECT_EQ(w.advance(INT64_MAX, INT64_MAX), End::REST);
  EXPECT_EQ(w.held_steps(), steps);
  EXPECT_TRUE(bitwise_equal(w.state(), rest));
}

// The memory bound: at most `capacity` entries, the least recently used evicted first; an entry
// is replaced only by one that knows more steps.
TEST(PhysicsCache, LeastRecentlyUsedEvictionAndNoShorterReplacement) {
  snake::Memo m(3);
  auto entry = [](int64_t steps) {
    snake::Memo::Entry e;
    e.steps = steps;
    e.state = std::vector<double>(4, static_cast<double>(steps));
    return e;
  };
  m.put("a", entry(10));
  m.put("b", entry(20));
  m.put("c", entry(30));
  snake::Memo::Entry got;
  ASSERT_TRUE(m.find("a", got));  // a is now the most recently used; b the least
  m.put("d", entry(40));
  EXPECT_EQ(m.size(), 3u);
  EXPECT_FALSE(m.find("b", got));
  EXPECT_TRUE(m.find("c", got));
  EXPECT_TRUE(m.find("d", got));
  ASSERT_TRUE(m.find("a", got));
  EXPECT_EQ(got.steps, 10);
  m.put("a", entry(5));  // shorter: kept as it was
  ASSERT_TRUE(m.find("a", got));
  EXPECT_EQ(got.steps, 10);
  m.put("a", entry(15));
  ASSERT_TRUE(m.find("a", got));
  EXPECT_EQ(got.steps, 15);
  EXPECT_EQ(got.state, std::vector<double>(4, 15.0));
  const snake::Memo::Stats st = m.stats();
  EXPECT_EQ(st.entries, 3u);
  EXPECT_EQ(st.evictions, 1u);
  EXPECT_EQ(st.stores, 5u);
  EXPECT_GT(st.bytes, 3 * 4 * sizeof(double));
  EXPECT_EQ(st.capacity, 3u);
}

// Worlds of one snake configuration on several threads (as parallel searchers make them) share
// its cache: every outcome equals the single-threaded one without the cache, for a cache large
// enough to keep everything (16 shards) and for one that evicts all the time (one shard).
TEST(PhysicsCache, SharedByThreadsWithoutChangingAResult) {
  Experiment plain = small_snake(0);
  const std::string prog = "ApplyForces ApplyForces";
  const Value torques[] = {49, 31, -34, 33, 0, -49, 100};
  const Time limits[] = {3, 6, 9, 14, 100000};
  struct Case {
    std::vector<Value> inputs;
    Time limit;
  };
  std::vector<Case> cases;
  for (int i = 0; i < 40; ++i)
    cases.push_back(
        {{torques[i % 7], torques[(i / 7) % 7], torques[(i * 3 + 1) % 7], torques[(i * 5 + 2) % 7]},
         limits[i % 5]});
  // a world is slow to make (MuJoCo allocates, the robot lands): one per thread, the inputs set
  // before each run
  std::vector<Outcome> want;
  Bench ref(plain, prog, cases[0].inputs);
  for (const Case& c : cases) {
    ref.set_inputs(c.inputs);
    want.push_back(run_and_undo(ref, c.limit));
  }
  for (int memo : {100000, 24}) {
    Experiment cached = small_snake(memo);
    const int threads = 4;
    std::vector<std::vector<Outcome>> got(threads);
    std::vector<std::thread> pool;
    for (int k = 0; k < threads; ++k)
      pool.emplace_back([&, k] {
        // each thread runs every case three times, starting at another place
        Bench b(cached, prog, cases[0].inputs);
        for (size_t n = 0; n < 3 * cases.size(); ++n) {
          const size_t i = (n + static_cast<size_t>(k) * 11) % cases.size();
          b.set_inputs(cases[i].inputs);
          got[k].push_back(run_and_undo(b, cases[i].limit));
        }
      });
    for (std::thread& t : pool) t.join();
    for (int k = 0; k < threads; ++k)
      for (size_t n = 0; n < got[k].size(); ++n) {
        const size_t i = (n + static_cast<size_t>(k) * 11) % cases.size();
        EXPECT_TRUE(got[k][n] == want[i])
            << "memo " << memo << ", thread " << k << ", case " << i << ": " << describe(got[k][n])
            << ", uncached " << describe(want[i]);
      }
    const snake::Memo::Stats st = snake_of(cached).memo()->stats();
    EXPECT_GT(st.hits, 0u) << memo;
    EXPECT_LE(st.entries, static_cast<size_t>(memo));
    if (memo == 24) {
      EXPECT_GT(st.evictions, 0u);
    }
  }
}

// The parallel searcher's workers make their own worlds from the experiment's one snake domain and
// share its cache. With the tree split finely enough that the snake's small phases are searched
// in parallel too, the summary (task 1 solved, task 2 given up at 2^19) equals the sequential
// uncached one.
TEST(PhysicsCache, ParallelSearchSharesTheCacheWithoutChangingAResult) {
  auto summary = [](int64_t memo, int threads) {
    Experiment x = snake_experiment({{"memo", memo}});
    x.search.max_phase = 19;
    Searcher s(x);
    s.set_parallelism({.threads = threads, .split_fraction = 1.0 / 1024, .split_budget = 0});
    nlohmann::json tasks = nlohmann::json::array();
    while (!s.finished()) tasks.push_back(task_json(s.model().lang, s.solve_next()));
    if (threads > 1) {
      EXPECT_GT(s.jobs_handed_out(), 100u);
    }
    return without_wall_times(make_summary(s, tasks));
  };
  const std::string want = summary(0, 1);
  EXPECT_EQ(summary(100000, 3), want);
  EXPECT_EQ(summary(50, 3), want);  // a cache that evicts all the time
}

// Runs the oops binary with `args` and the environment assignments `env` ("" for none); returns
// its exit status.
int oops_cli(const std::string& env, const std::string& args) {
  return std::system((env + " '" + OOPS_BINARY + "' " + args + " >/dev/null 2>&1").c_str());
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  nlohmann::json j;
  in >> j;
  return j;
}

// A short snake run (task 1 solved, task 2 given up at T = 2^19, some 2000 ApplyForces) gives
// the same summary.json with the cache, without it (OOPS_PHYSICS_CACHE=0) and with a tiny one
// that evicts all the time, except the wall times and the cache's own statistics.
TEST(PhysicsCache, CachedAndUncachedRunsWriteTheSameSummary) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(testing::TempDir()) / "oops-physics-cache";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ifstream in(std::string(OOPS_SOURCE_DIR) + "/experiments/snake.toml");
  std::stringstream toml;
  toml << in.rdbuf();
  std::string text = toml.str();
  const size_t at = text.find("variant = \"newest\"");
  ASSERT_NE(at, std::string::npos);
  text.insert(at, "max_phase = 22\n");  // tasks 1 and 2 (2^18, 2^19), task 3 given up
  const std::string exp = (dir / "snake-short.toml").string();
  std::ofstream(exp) << text;

  std::vector<nlohmann::json> summaries;
  for (const char* env : {"", "OOPS_PHYSICS_CACHE=0", "OOPS_PHYSICS_CACHE=20"}) {
    const std::string out = (dir / ("run" + std::to_string(summaries.size()))).string();
    ASSERT_EQ(oops_cli(env, "run '" + exp + "' -q --out '" + out + "'"), 0) << env;
    summaries.push_back(read_json(out + "/summary.json"));
  }
  const nlohmann::json& cache = summaries[0]["physics_cache"];
  EXPECT_TRUE(cache["enabled"].get<bool>());
  EXPECT_GT(cache["hits"].get<uint64_t>(), 100u);
  EXPECT_GT(cache["steps_saved"].get<uint64_t>(), 0u);
  EXPECT_GT(cache["bytes"].get<uint64_t>(), 0u);
  EXPECT_FALSE(summaries[1]["physics_cache"]["enabled"].get<bool>());
  EXPECT_GT(summaries[2]["physics_cache"]["evictions"].get<uint64_t>(), 0u);
  for (nlohmann::json& j : summaries) {
    for (auto& t : j["tasks"]) t.erase("wall_s");
    j["totals"].erase("wall_s");
    j.erase("physics_cache");
  }
  ASSERT_EQ(summaries[0]["tasks"].size(), 3u);
  EXPECT_TRUE(summaries[0]["tasks"][0]["solved"].get<bool>());
  EXPECT_TRUE(summaries[0]["tasks"][1]["solved"].get<bool>());
  EXPECT_FALSE(summaries[0]["tasks"][2]["solved"].get<bool>());
  EXPECT_EQ(summaries[0], summaries[1]);
  EXPECT_EQ(summaries[0], summaries[2]);
}

// Two runs give the same summary, with the transposition cache or without it.
TEST(SnakeSearch, ReproducibleWithAndWithoutMemo) {
  std::vector<std::string> sigs;
  for (int memo : {100000, 100000, 0}) {
    Experiment x = snake_experiment({{"memo", memo}});
    Searcher s(x);
    nlohmann::json results = nlohmann::json::array({task_json(s.model().lang, s.solve_next())});
    sigs.push_back(without_wall_times(make_summary(s, results)));
  }
  EXPECT_EQ(sigs[0], sigs[1]);
  EXPECT_EQ(sigs[0], sigs[2]);
}

}  // namespace
}  // namespace oops
