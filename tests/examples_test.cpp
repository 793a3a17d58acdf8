// The examples domain (docs/domains.md, "The examples domain"): its goal test and cost, the stack
// and exact_stack options, the three ways to give examples and their errors, the run directory's
// copy of a data file, and a family solved by the search.
#include "domains/examples/examples.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "domains/registry.hpp"
#include "run/analysis/exec.hpp"
#include "run/rundir/run.hpp"
#include "run/rundir/summary.hpp"
#include "run/rundir/text.hpp"
#include "search/memory.hpp"
#include "search/search.hpp"

namespace oops {
namespace {

namespace fs = std::filesystem;

// a fresh scratch folder for one test
std::string scratch(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("oops-examples-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

void write(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// An experiment of the examples domain over a small arithmetic language, with `options` (TOML
// lines after [tasks.options]) and instances 1..n (0: none named, so every problem), with
// `search` lines added to [search].
std::string experiment_text(const std::string& options, int n = 0, const std::string& search = "") {
  return "name = \"t\"\n"
         "[language]\n"
         "instructions = [\"c0\", \"c1\", \"c2\", \"c3\", \"inc\", \"dec\", \"by2\", \"add\", "
         "\"sub\", \"mul\", \"div\", \"powr\", \"up\", \"ex\", \"del\", \"toD\", \"fromD\"]\n"
         "[search]\nmax_phase = 30\n" +
         search + "[[tasks]]\ndomain = \"examples\"\n" +
         (n > 0 ? "instances = [1, " + std::to_string(n) + "]\n" : std::string()) +
         "[tasks.options]\n" + options + "\n";
}

std::vector<TaskResult> solve_all(const Experiment& x) {
  Searcher s(x);
  std::vector<TaskResult> r;
  while (!s.finished()) r.push_back(s.solve_next());
  return r;
}

const Examples& examples_of(const Experiment& x) {
  return static_cast<const Examples&>(*x.families.at(0).domain);
}

// A task tape of example n of `d` with its inputs, then `ds` and `Ds` replacing the stacks if
// given.
Tape tape_of(const Examples& d, int64_t n) {
  Limits l;
  l.ds = l.Ds = 64;
  Tape tp = make_task_tape(l, 20, &d, n);
  init_task_tape(tp, 1, std::vector<Value>(21, 1));
  return tp;
}

void set_stack(Tape& tp, bool on_Ds, const std::vector<Value>& v) {
  const int64_t base = on_Ds ? tp.Ds0() : tp.ds0();
  for (size_t k = 0; k < v.size(); ++k) tp.init_set(base + 1 + static_cast<int64_t>(k), v[k]);
  tp.init_set(on_Ds ? Tape::DDP : Tape::DP, static_cast<Value>(v.size()));
}

struct Goal {
  bool solved;
  Time cost;
};
Goal goal(const Examples& d, Tape& tp, bool on_Ds, const std::vector<Value>& stack) {
  set_stack(tp, on_Ds, stack);
  Time cost = 0;
  const bool s = d.solved(tp, &cost);
  return {s, cost};
}

TEST(Examples, GoalTestComparesTheTopAndCostsTheEntriesItReads) {
  const Examples d({{{{5}, {1, 2, 3}}}, false, false, {}, GoalTiming::AT_END, {}});
  Tape tp = tape_of(d, 1);
  EXPECT_EQ(tp.ds_values(), std::vector<Value>{5});  // the input, nothing else
  const auto g = [&](const std::vector<Value>& s) { return goal(d, tp, false, s); };
  // the outputs bottom first, the last on top: three entries read
  EXPECT_TRUE(g({1, 2, 3}).solved);
  EXPECT_EQ(g({1, 2, 3}).cost, 3);
  // from the top down, stopping at the first mismatch
  EXPECT_FALSE(g({1, 2, 4}).solved);
  EXPECT_EQ(g({1, 2, 4}).cost, 1);
  EXPECT_EQ(g({1, 9, 3}).cost, 2);
  EXPECT_EQ(g({9, 2, 3}).cost, 3);
  // a stack too short: what it has is read; an empty one costs the minimum, 1
  EXPECT_FALSE(g({2, 3}).solved);
  EXPECT_EQ(g({2, 3}).cost, 2);
  EXPECT_EQ(g({}).cost, 1);
  // entries below the outputs are allowed without exact_stack
  EXPECT_TRUE(g({7, 7, 1, 2, 3}).solved);
  EXPECT_EQ(g({7, 7, 1, 2, 3}).cost, 3);
}

TEST(Examples, ExactStackRefusesEntriesBelowTheOutputs) {
  const Examples d({{{{5}, {1, 2}}}, false, true, {}, GoalTiming::AT_END, {}});
  Tape tp = tape_of(d, 1);
  EXPECT_TRUE(goal(d, tp, false, {1, 2}).solved);
  EXPECT_EQ(goal(d, tp, false, {1, 2}).cost, 2);
  // the wrong depth is known from dp alone: the minimum cost
  EXPECT_FALSE(goal(d, tp, false, {0, 1, 2}).solved);
  EXPECT_EQ(goal(d, tp, false, {0, 1, 2}).cost, 1);
  EXPECT_FALSE(goal(d, tp, false, {2}).solved);
  EXPECT_EQ(goal(d, tp, false, {2}).cost, 1);
}

TEST(Examples, StackDsPutsInputsAndOutputsOnDs) {
  const Examples d({{{{4, 6}, {10}}}, true, false, {}, GoalTiming::AT_END, {}});
  Tape tp = tape_of(d, 1);
  EXPECT_EQ(tp.Ds_values(), (std::vector<Value>{4, 6}));
  EXPECT_TRUE(tp.ds_values().empty());
  // ds is not looked at
  set_stack(tp, false, {10});
  EXPECT_FALSE(goal(d, tp, true, {4, 6}).solved);
  EXPECT_TRUE(goal(d, tp, true, {4, 10}).solved);
  EXPECT_EQ(d.results(tp)["Ds"], (std::vector<Value>{4, 10}));
}

TEST(Examples, TheInterpreterLoopChargesWhatSolvedCharges) {
  // tested after every instruction: "by2 inc" on 10 -> 21, exact: after by2 the depth is right
  // and the top is wrong (1 unit), after inc the top matches (1 unit); with the two
  // instructions, 4 units
  const Experiment x =
      parse_experiment(experiment_text("goal_at = \"every_instruction\"\nexact_stack = true\n"
                                       "examples = [{ in = 10, out = 21 }]",
                                       1),
                       "inline");
  const ExecOutcome o = execute_programs(x, {"by2 inc"}, 0, 1, 1000);
  EXPECT_EQ(o.stop, Stop::SOLVED);
  EXPECT_EQ(o.time_units, 4);
  // on Ds, with no inputs: the four instructions, then the tests after c2 (Ds empty: 1), toD
  // (the top matches, the entry below is missing: 1), c2 (1) and toD (both match: 2)
  const Experiment y =
      parse_experiment(experiment_text("goal_at = \"every_instruction\"\nstack = \"Ds\"\n"
                                       "examples = [{ in = [], out = [2, 2] }]",
                                       1),
                       "inline");
  const ExecOutcome p = execute_programs(y, {"c2 toD c2 toD"}, 0, 1, 1000);
  EXPECT_EQ(p.stop, Stop::SOLVED);
  EXPECT_EQ(p.time_units, 4 + 1 + 1 + 1 + 2);
  EXPECT_EQ(p.results["Ds"], (std::vector<Value>{2, 2}));
  // tested at the end (the default): the instructions, then one test where the program asks for
  // its next token, charged as after an instruction
  const Experiment xe = parse_experiment(
      experiment_text("exact_stack = true\nexamples = [{ in = 10, out = 21 }]", 1), "inline");
  const ExecOutcome oe = execute_programs(xe, {"by2 inc"}, 0, 1, 1000);
  EXPECT_EQ(oe.stop, Stop::SOLVED);
  EXPECT_EQ(oe.time_units, 2 + 1);
  const Experiment ye = parse_experiment(
      experiment_text("stack = \"Ds\"\nexamples = [{ in = [], out = [2, 2] }]", 1), "inline");
  const ExecOutcome pe = execute_programs(ye, {"c2 toD c2 toD"}, 0, 1, 1000);
  EXPECT_EQ(pe.stop, Stop::SOLVED);
  EXPECT_EQ(pe.time_units, 4 + 2);
  // a budget one unit short of the end test: out of time, not solved
  EXPECT_EQ(execute_programs(ye, {"c2 toD c2 toD"}, 0, 1, 5).stop, Stop::INTERRUPT);
}

// A function's answer is what it leaves at its end: passing through the expected value, or
// counting until the test would stop it, solves nothing; returning from the main program ends it.
TEST(Examples, AFunctionIsJudgedByWhatItLeavesAtItsEnd) {
  const Experiment x =
      parse_experiment(experiment_text("examples = [{ in = 5, out = 7 }]", 1), "inline");
  // 5 -> 6 -> 7 -> 8: passes 7 on the way
  EXPECT_NE(execute_programs(x, {"inc inc inc"}, 0, 1, 1000).stop, Stop::SOLVED);
  EXPECT_EQ(execute_programs(x, {"inc inc"}, 0, 1, 1000).stop, Stop::SOLVED);
  // the same reading after every instruction says solved for the first
  const Experiment every = parse_experiment(
      experiment_text("goal_at = \"every_instruction\"\nexamples = [{ in = 5, out = 7 }]", 1),
      "inline");
  EXPECT_EQ(execute_programs(every, {"inc inc inc"}, 0, 1, 1000).stop, Stop::SOLVED);
  // a declared program that returns from the main program ends it there: right, or a halt
  const Language lang = x.language();
  std::string t = experiment_text("examples = [{ in = 5, out = 7 }]", 1);
  const std::string list_end = "\"toD\", \"fromD\"]";
  t.replace(t.find(list_end), list_end.size(), "\"toD\", \"fromD\", \"ret\"]");
  const Experiment r = parse_experiment(t, "inline");
  EXPECT_EQ(execute_programs(r, {"inc inc ret inc"}, 0, 1, 1000).stop, Stop::SOLVED);
  const ExecOutcome wrong = execute_programs(r, {"inc ret inc"}, 0, 1, 1000);
  EXPECT_EQ(wrong.stop, Stop::HALT);
  EXPECT_NE(std::string(wrong.reason).find("returned without the expected answer"),
            std::string::npos);
}

// A problem is all its examples at once: one task, one ring, solved by a program that ends right
// on each (the examples experiments shipped: 2n + 1, 2^n, n^2, the triangle numbers), which is
// then right on examples it never saw.
TEST(Examples, AProblemIsOneTaskSolvedOnAllItsExamples) {
  for (const auto& [name, want] : std::vector<std::pair<std::string, std::string>>{
           {"examples-affine", "by2 inc"},
           {"examples-square", "c2 powr"},
           {"examples-pow2", "c2 ex powr"},
           {"examples-triangle", "up inc mul c2 div"}}) {
    const Experiment x = load_experiment(name);
    const std::vector<TaskResult> r = solve_all(x);
    ASSERT_EQ(r.size(), 1u) << name;
    EXPECT_TRUE(r[0].solved) << name;
    EXPECT_EQ(r[0].tapes, x.families[0].domain->tapes(1).size()) << name;
    EXPECT_GE(r[0].tapes, 8u) << name;
    EXPECT_EQ(x.language().format(r[0].program), want) << name;
    // its results: one entry per example, each ending as expected
    ASSERT_EQ(r[0].results.size(), r[0].tapes) << name;
    for (const nlohmann::json& e : r[0].results) EXPECT_EQ(e["ds"], e["expected"]) << name;
  }
  // right on inputs beyond the examples: exec runs a program on each of a problem's examples
  const Experiment unseen = parse_experiment(
      experiment_text("exact_stack = true\nexamples = [{ in = 1000, out = 2001 }, { in = -7, out = "
                      "-13 }]"),
      "inline");
  const TaskRun run = execute_task(unseen, {"by2 inc"}, 0, 1, 100);
  EXPECT_FALSE(run.single);
  ASSERT_EQ(run.training, 2u);
  EXPECT_EQ(run.solved(0, 2), 2u);
  EXPECT_EQ(execute_task(unseen, {"by2"}, 0, 1, 100).solved(0, 2), 0u);
}

TEST(Examples, InlineJsonlAndCsvGiveTheSameExamples) {
  const std::string d = scratch("forms");
  const std::vector<Example> expected = {{{3}, {7}}, {{-2, 5}, {1}}, {{}, {4, -9}}};
  // one problem of three examples
  write(d + "/inline.toml",
        experiment_text("examples = [{ in = 3, out = 7 }, { in = [-2, 5], out = [1] }, "
                        "{ out = [4, -9] }]"));
  write(d + "/data/e.jsonl",
        "{\"in\": 3, \"out\": 7}\n\n{\"in\": [-2, 5], \"out\": [1]}\r\n{\"out\": [4, -9]}");
  write(d + "/jsonl.toml", experiment_text("file = \"data/e.jsonl\""));
  // CSV: a fixed number of columns, so the third example is written with two inputs here
  write(d + "/e.csv", "in,in,out,out\n0,3,0,7\n-2,5,1,1\n 1 , 2 ,4,-9\n");
  write(d + "/csv.toml", experiment_text("file = \"e.csv\""));
  EXPECT_EQ(examples_of(load_experiment(d + "/inline.toml")).config().examples, expected);
  const Experiment j = load_experiment(d + "/jsonl.toml");
  EXPECT_EQ(examples_of(j).config().examples, expected);
  ASSERT_EQ(j.data_files.size(), 1u);
  EXPECT_EQ(j.data_files[0].path, "data/e.jsonl");
  const std::vector<Example> csv = {{{0, 3}, {0, 7}}, {{-2, 5}, {1, 1}}, {{1, 2}, {4, -9}}};
  EXPECT_EQ(examples_of(load_experiment(d + "/csv.toml")).config().examples, csv);
  // files are relative to the experiment, not to the current folder
  EXPECT_EQ(
      examples_of(parse_experiment(experiment_text("file = \"e.csv\""), "x", d)).config().examples,
      csv);
}

// Each malformed input gives one line that names the file and line.
TEST(Examples, MalformedFilesNameFileAndLine) {
  const std::string d = scratch("malformed");
  struct Case {
    std::string file, text, message;
  };
  const std::vector<Case> cases = {
      {"a.jsonl", "{\"in\": 1, \"out\": 2}\n{\"in\": 1, \"out\": 2\n", "a.jsonl:2: invalid JSON"},
      {"a.jsonl", "[1, 2]\n", "a.jsonl:1: an example must be a table"},
      {"a.jsonl", "\n\n{\"in\": 1, \"result\": 2}\n", "a.jsonl:3: unknown key 'result'"},
      {"a.jsonl", "{\"in\": 1.5, \"out\": 2}\n", "a.jsonl:1: 'in' must be integers (got 1.5)"},
      {"a.jsonl", "{\"in\": 1}\n", "a.jsonl:1: an example needs 'out'"},
      {"a.jsonl", "{\"in\": 1, \"out\": []}\n", "a.jsonl:1: an example needs 'out'"},
      {"a.jsonl", "{\"out\": 9223372036854775808}\n",
       "a.jsonl:1: 'out' 9223372036854775808 is out"},
      {"a.jsonl", "{\"out\": [[[[1]]]]}\n", "a.jsonl:1: nested too deeply"},
      {"a.jsonl", "{\"out\": [\"1\"]}\n", "a.jsonl:1: 'out' must be integers"},
      {"a.jsonl", "\n \n", "a.jsonl: no examples"},
      {"b.csv", "", "b.csv:1: the first line must be the header"},
      {"b.csv", "x,out\n1,2\n", "b.csv:1: column 1 is named 'x'"},
      {"b.csv", "in,in\n1,2\n", "b.csv:1: the header names no out column"},
      {"b.csv", "in,out\n1,2\n1,2,3\n", "b.csv:3: 3 fields, the header has 2"},
      {"b.csv", "in,out\n1,2\n\n3,x\n", "b.csv:4: field 2 ('x') is not an integer"},
      {"b.csv", "in,out\n1,\n", "b.csv:2: field 2 ('') is not an integer"},
      {"b.csv", "in,out\n+1,2\n", "b.csv:2: field 1 ('+1') is not an integer"},
      {"b.csv", "in,out\n1,2.0\n", "b.csv:2: field 2 ('2.0') is not an integer"},
      {"b.csv", "in,out\n99999999999999999999,2\n",
       "b.csv:2: field 1 ('99999999999999999999') is "
       "out of range"},
      {"b.csv", "in,out\n", "b.csv: no examples"},
  };
  for (const Case& c : cases) {
    write(d + "/" + c.file, c.text);
    write(d + "/x.toml", experiment_text("file = \"" + c.file + "\"", 1));
    const std::string e = error_of([&] { load_experiment(d + "/x.toml"); });
    // the experiment's line of the options, then the data file's own place
    EXPECT_NE(e.find(d + "/x.toml:"), std::string::npos) << e;
    EXPECT_NE(e.find(d + "/" + c.message), std::string::npos) << c.text << " -> " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
}

TEST(Examples, BadOptionsAreOneLineErrors) {
  const std::string d = scratch("options");
  write(d + "/e.csv", "in,out\n1,2\n");
  write(d + "/e.txt", "in,out\n1,2\n");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "examples needs options"},
      {"stack = \"ds\"", "give 'examples', 'file', 'problems' or 'problems_file'"},
      {"file = \"e.csv\"\nexamples = [{ out = 1 }]", "not both"},
      {"file = \"../e.csv\"", "must be a relative path inside the experiment's folder"},
      {"file = \"" + d + "/e.csv\"", "must be a relative path inside the experiment's folder"},
      {"file = \"e.tsv\"", "must end in .jsonl, .csv, .txt (an OEIS b-file) or .json"},
      {"file = \"missing.csv\"", "missing.csv: cannot read (No such file or directory)"},
      {"file = 3", "'file' must be a string"},
      {"examples = [{ out = 1 }]\nstack = \"DS\"", "'stack' must be \"ds\" or \"Ds\""},
      {"examples = [{ out = 1 }]\nexact_stack = 1", "'exact_stack' must be true or false"},
      {"examples = [{ out = 1 }]\nmode = \"prefix\"", "unknown examples option 'mode'"},
      {"examples = [{ out = 1 }, { in = 2 }]", "example 2: an example needs 'out'"},
      {"examples = []", "'examples': no examples"},
      {"examples = { in = 1, out = 2 }", "'examples' must be an array"},
      {"examples = [{ in = 1, out = 2 }, 7]", "example 2: an example must be a table"},
      // the split into training and held-out examples
      {"examples = [{ out = 1 }]\ntrain = 2", "1 examples; 'train' = 2 needs at least that many"},
      {"examples = [{ out = 1 }]\ntrain = 0", "'train' must be an integer >= 1"},
      {"examples = [{ out = 1 }]\ntest = \"rest\"", "needs 'train = K'"},
      {"examples = [{ out = 1 }]\ntest = 3", "needs 'train = K'"},
      {"examples = [{ out = 1 }]\ntest = -1", "'test' must be an integer >= 0"},
      {"examples = [{ out = 1 }]\ntest = \"all\"", "'test' must be \"rest\", a count"},
      // many problems
      {"examples = [{ out = 1 }]\nproblems = [{ examples = [{ out = 1 }] }]", "give one of"},
      {"problems = []", "'problems' must be an array of tables"},
      {"problems = [{ examples = [{ out = 1 }] }, 3]", "problem 2: must be a table"},
      {"problems = [{ name = \"a\" }]", "problem 1: needs 'examples' or 'file'"},
      {"problems = [{ examples = [{ out = 1 }], stack = \"Ds\" }]",
       "problem 1: unknown examples option 'stack' (examples, file, train, test, test_file, name)"},
      {"problems = [{ name = \"a\", examples = [{ out = 1 }] }, { name = \"a\", examples = [{ "
       "out = 2 }] }]",
       "two problems are named a"},
      {"problems = [{ name = \"\", examples = [{ out = 1 }] }]", "1 to 64 printable characters"},
      {"problems = [{ examples = [{ out = 1 }] }]\ntest = [{ out = 2 }]",
       "belong in each problem's table"},
      {"examples = [{ out = 1 }]\nsequences = [\"A000045\"]", "go with 'problems_file'"},
      {"problems_file = \"missing\"", "missing: cannot read"},
  };
  for (const auto& [options, message] : cases) {
    write(d + "/x.toml", experiment_text(options, 1));
    const std::string e = error_of([&] { load_experiment(d + "/x.toml"); });
    EXPECT_NE(e.find(message), std::string::npos) << options << " -> " << e;
    EXPECT_EQ(e.rfind(d + "/x.toml:", 0), 0u) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  // instances beyond the problems, inputs that ds cannot hold, and no options at all
  EXPECT_NE(error_of([] {
              parse_experiment(experiment_text("examples = [{ out = 1 }, { out = 2 }]", 3), "i");
            }).find("instance 3 is no problem (there is one, 1: all its examples make one task"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              parse_experiment(experiment_text("problems = [{ examples = [{ out = 1 }] }, { "
                                               "examples = [{ out = 2 }] }]",
                                               3),
                               "i");
            }).find("instance 3 is no problem (there are 2: 1..2)"),
            std::string::npos);
  std::string nine = "examples = [{ in = [1, 2, 3, 4, 5, 6, 7, 8, 9], out = 1 }]";
  EXPECT_NE(error_of([&] {
              parse_experiment(experiment_text(nine, 1) + "[limits]\nds = 8\n", "i");
            }).find("example 1 has 9 inputs; [limits] ds = 8 holds fewer"),
            std::string::npos);
  const std::string bare =
      "name = \"t\"\n[language]\ninstructions = [\"inc\"]\n[[tasks]]\ndomain = \"examples\"\n"
      "instances = [1, 1]\n";
  EXPECT_NE(error_of([&] { parse_experiment(bare, "i"); }).find("examples: no examples"),
            std::string::npos);
}

// examples-affine: the eight examples are one task, solved by the shortest program that maps
// each, by2 inc, which is right on the two held-out ones as well.
TEST(Examples, SearchFindsTheGeneralAffineProgram) {
  const Experiment x = load_experiment("examples-affine");
  const std::vector<TaskResult> r = solve_all(x);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_TRUE(r[0].solved);
  EXPECT_EQ(r[0].search, "fresh");
  EXPECT_EQ(x.language().format(r[0].program), "by2 inc");
  EXPECT_EQ(r[0].tapes, 8u);
  EXPECT_EQ(r[0].held_out_passed, 2u);
  EXPECT_EQ(r[0].held_out_total, 2u);
  // derived: it is 2n + 1 with the input consumed, so oops exec finds it right on every example
  const TaskRun run = execute_task(x, {"by2 inc"}, 0, 1, 100);
  EXPECT_EQ(run.solved(0, run.training), 8u);
  EXPECT_EQ(run.solved(run.training, run.tapes.size()), 2u);
}

// Problems are separate: a fresh program is tested on its own problem's examples only, in either
// variant. Problem 1 wants 1 -> 2, problem 2 1 -> 5: were problem 1's example in problem 2's ring,
// no program could solve both, and without prolongations (LSEARCH) the run would end there.
TEST(Examples, AProblemsRingIsItsOwnExamples) {
  const std::string problems =
      "exact_stack = true\nproblems = [{ examples = [{ in = 1, out = 2 }] }, "
      "{ examples = [{ in = 1, out = 5 }, { in = 2, out = 6 }] }]";
  for (const std::string variant : {"universal", "newest"}) {
    const Experiment x = parse_experiment(
        experiment_text(problems, 0, "variant = \"" + variant + "\"\nincremental = false\n"),
        "inline");
    const std::vector<TaskResult> r = solve_all(x);
    ASSERT_EQ(r.size(), 2u) << variant;
    EXPECT_TRUE(r[1].solved) << variant;
    EXPECT_EQ(r[1].tapes, 2u) << variant;
    const std::string program = x.language().format(r[1].program);
    EXPECT_EQ(execute_task(x, {program}, 0, 2, 1000).solved(0, 2), 2u) << program;
    EXPECT_EQ(execute_task(x, {program}, 0, 1, 1000).solved(0, 1), 0u) << program;
  }
  // the state reading of the goal (tested after every instruction) keeps the problem one ring
  const Experiment every =
      parse_experiment(experiment_text("goal_at = \"every_instruction\"\n" + problems), "inline");
  const std::vector<TaskResult> re = solve_all(every);
  ASSERT_EQ(re.size(), 2u);
  EXPECT_TRUE(re[1].solved);
}

TEST(Examples, RunDirectoryKeepsTheDataFileForResume) {
  const std::string d = scratch("resume");
  write(d + "/exp/data/sq.jsonl",
        "{\"in\": 2, \"out\": 4}\n{\"in\": 3, \"out\": 9}\n{\"in\": 5, \"out\": 25}\n");
  write(d + "/exp/data/double.csv", "in,out\n2,4\n3,6\n");
  write(d + "/exp/x.toml",
        experiment_text("exact_stack = true\nproblems = [{ name = \"square\", file = "
                        "\"data/sq.jsonl\" }, { name = \"double\", file = \"data/double.csv\" "
                        "}, { name = \"inc\", examples = [{ in = 2, out = 3 }] }]"));
  const Experiment x = load_experiment(d + "/exp/x.toml");
  RunOptions opt;
  opt.out_dir = d + "/run";
  opt.quiet = true;
  opt.max_tasks = 1;
  run_experiment(x, opt);
  EXPECT_TRUE(fs::exists(d + "/run/data/sq.jsonl"));
  EXPECT_TRUE(fs::exists(d + "/run/data/double.csv"));
  // the original may change or go: the run has its copy
  fs::remove_all(d + "/exp");
  opt.max_tasks = 3;  // beyond the run's own --tasks 1
  resume_experiment(d + "/run", opt);
  const nlohmann::json summary = read_summary(d + "/run");
  ASSERT_EQ(summary["tasks"].size(), 3u);
  EXPECT_EQ(summary["tasks"][0]["name"], "examples square");
  EXPECT_EQ(summary["tasks"][0]["tapes"], 3);
  EXPECT_EQ(summary["tasks"][0]["results"][2]["expected"], (std::vector<Value>{25}));
  EXPECT_EQ(summary["tasks"][1]["name"], "examples double");
  EXPECT_EQ(summary["tasks"][2]["index"], 3);
  EXPECT_FALSE(summary["tasks"][2].contains("tapes"));  // one tape
  for (const auto& t : summary["tasks"]) EXPECT_TRUE(t["solved"].get<bool>()) << t["name"];
}

// A run directory keeps its data files at their paths, written with experiment.toml before the
// directory appears; one with anything else in it is refused and left as it was.
TEST(Examples, ARunDirectoryKeepsItsDataFiles) {
  const std::string d = scratch("cut");
  write(d + "/exp/data/sq.jsonl", "{\"in\": 2, \"out\": 4}\n");
  write(d + "/exp/x.toml", experiment_text("file = \"data/sq.jsonl\"", 1));
  const Experiment x = load_experiment(d + "/exp/x.toml");
  RunOptions opt;
  opt.quiet = true;
  opt.out_dir = d + "/run";
  run_experiment(x, opt);
  EXPECT_EQ(load_experiment(d + "/run/experiment.toml").data_files[0].text, x.data_files[0].text);
  opt.out_dir = d + "/other";
  write(d + "/other/data/notes.txt", "mine");
  EXPECT_NE(error_of([&] { run_experiment(x, opt); }).find("already exists and is not empty"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(d + "/other/experiment.toml"));
}

// Held-out examples: never searched, the found program is run on them, and the run says how
// many it got right. train = K learns from the first K examples and holds out the rest (test =
// "rest", the default with train) or the next M (test = M); test = [...] and test_file give them
// apart.
TEST(Examples, HeldOutExamplesSayWhetherAProgramGeneralizes) {
  const std::string examples =
      "exact_stack = true\nexamples = [{ in = 1, out = 3 }, { in = 2, out = 5 }, "
      "{ in = 3, out = 7 }, { in = 10, out = 21 }, { in = -4, out = -7 }]\n";
  const auto only = [](const Experiment& x) {
    const std::vector<TaskResult> r = solve_all(x);
    EXPECT_EQ(r.size(), 1u);
    return r.at(0);
  };
  // one example to learn from: a program that fits 1 -> 3 alone, wrong beyond it
  const Experiment one = parse_experiment(experiment_text(examples + "train = 1"), "inline");
  const TaskResult r1 = only(one);
  EXPECT_EQ(r1.tapes, 1u);
  EXPECT_EQ(r1.held_out_total, 4u);
  EXPECT_LT(r1.held_out_passed, 4u) << one.language().format(r1.program);
  EXPECT_EQ(task_json(one.language(), r1)["held_out"]["total"], 4);
  // three: 2n + 1, right on both held out
  const Experiment rest =
      parse_experiment(experiment_text(examples + "train = 3\ntest = \"rest\""), "inline");
  const TaskResult r3 = only(rest);
  EXPECT_EQ(r3.tapes, 3u);
  EXPECT_EQ(rest.language().format(r3.program), "by2 inc");
  EXPECT_EQ(r3.held_out_passed, 2u);
  EXPECT_EQ(r3.held_out_total, 2u);
  EXPECT_EQ(task_json(rest.language(), r3)["held_out"],
            (nlohmann::json{{"passed", 2}, {"total", 2}}));
  EXPECT_EQ(held_out_text(0, 2), "generalizes 0/2 (not general)");
  EXPECT_EQ(held_out_text(2, 2), "generalizes 2/2");
  // test = M: the next M only
  EXPECT_EQ(only(parse_experiment(experiment_text(examples + "train = 3\ntest = 1"), "inline"))
                .held_out_total,
            1u);
  // no held-out examples: every example is learned from, nothing said
  const TaskResult all = only(parse_experiment(experiment_text(examples), "inline"));
  EXPECT_EQ(all.tapes, 5u);
  EXPECT_EQ(all.held_out_total, 0u);
  // given inline, and in a file
  const Experiment inline_test = parse_experiment(
      experiment_text(examples + "test = [{ in = 100, out = 201 }, { in = 7, out = 14 }]"),
      "inline");
  const TaskResult ri = only(inline_test);
  EXPECT_EQ(ri.held_out_total, 2u);
  EXPECT_EQ(ri.held_out_passed, 1u);  // 7 -> 14 is no 2n + 1
  const std::string d = scratch("heldout");
  write(d + "/t.csv", "in,out\n100,201\n7,15\n-50,-99\n");
  write(d + "/x.toml", experiment_text(examples + "test_file = \"t.csv\""));
  const TaskResult rf = only(load_experiment(d + "/x.toml"));
  EXPECT_EQ(rf.held_out_total, 3u);
  EXPECT_EQ(rf.held_out_passed, 3u);
  // the options' errors
  for (const char* bad : {"test = \"all\"", "test = \"rest\"\ntest_file = \"t.csv\"", "test = 2"})
    EXPECT_NE(
        error_of([&] { parse_experiment(experiment_text(examples + bad), "inline"); }).find("test"),
        std::string::npos)
        << bad;
}

// Problems in sequence: with [search] unsolved = "next_task" a problem given up is reported so
// and the next is searched, with the code frozen so far; with "stop" (the default) the run ends
// there.
TEST(Examples, AnUnsolvedProblemIsPassedOverWhenAsked) {
  // problem 1: no inputs, outputs 15 and 1: no program ends with both (the same tape each time)
  const std::string tasks =
      "[[tasks]]\ndomain = \"examples\"\n"
      "options = { exact_stack = true, problems = [{ examples = [{ out = 15 }, { out = 1 }] }, "
      "{ examples = [{ in = 1, out = 3 }, { in = 2, out = 5 }, { in = 7, out = 15 }] }] }\n"
      "[[tasks]]\ndomain = \"examples\"\n"
      "options = { exact_stack = true, examples = [{ in = 4, out = 16 }, { in = 5, out = 25 }] }\n";
  auto run = [&](const std::string& unsolved) {
    const Experiment x = parse_experiment(
        "name = \"seq\"\n[language]\ninstructions = [\"c1\", \"c2\", \"c3\", \"inc\", \"by2\", "
        "\"add\", \"mul\", \"up\"]\n[search]\nmax_phase = 16\n" +
            unsolved + tasks,
        "inline");
    return std::pair(solve_all(x), x.language());
  };
  const auto [stopped, lang_a] = run("");
  ASSERT_EQ(stopped.size(), 1u);
  EXPECT_FALSE(stopped[0].solved);  // given up within 2^16
  EXPECT_EQ(stopped[0].T, Time{1} << 16);
  const auto [passed, lang] = run("unsolved = \"next_task\"\n");
  ASSERT_EQ(passed.size(), 3u);  // the same, then problem 2 and the next family's one problem
  EXPECT_FALSE(passed[0].solved);
  EXPECT_TRUE(passed[1].solved);
  EXPECT_TRUE(passed[2].solved);
  EXPECT_EQ(passed[1].index, 2u);
  EXPECT_EQ(passed[2].task.family, 1u);
  EXPECT_EQ(lang.format(passed[1].program), "by2 inc");
  EXPECT_THROW(parse_experiment("name = \"seq\"\n[language]\ninstructions = [\"c1\"]\n[search]\n"
                                "unsolved = \"skip\"\n" +
                                    tasks,
                                "inline"),
               Error);
  // a budget per family: [[tasks]] max_phase gives its tasks up sooner than [search]'s
  std::string own = tasks;
  own.insert(own.find("options"), "max_phase = 12\n");
  const Experiment budget = parse_experiment(
      "name = \"seq\"\n[language]\ninstructions = [\"c1\", \"c2\", \"c3\", \"inc\", \"by2\", "
      "\"add\", \"mul\", \"up\"]\n[search]\nmax_phase = 16\nunsolved = \"next_task\"\n" +
          own,
      "inline");
  EXPECT_EQ(budget.families[0].max_phase, 12);
  const std::vector<TaskResult> rb = solve_all(budget);
  ASSERT_EQ(rb.size(), 3u);
  EXPECT_EQ(rb[0].T, Time{1} << 12);
  EXPECT_EQ(lang.format(rb[1].program), "by2 inc");
}

// A function family's search split over threads (tasks that end right wait out of the ring in
// every worker's replay too) is the sequential one.
TEST(Examples, AtEndGoalsSearchTheSameOnThreads) {
  const Experiment x = load_experiment("examples-triangle");
  auto run = [&](int threads) {
    Searcher s(x);
    if (threads > 1) {
      s.set_parallelism({.threads = threads, .split_fraction = 1e-3, .split_budget = 1000});
    }
    std::vector<std::pair<std::vector<Token>, SearchStats>> out;
    while (!s.finished()) {
      const TaskResult r = s.solve_next();
      out.push_back({r.program, r.stats});
    }
    return std::pair(out, s.jobs_handed_out());
  };
  const auto [one, no_jobs] = run(1);
  const auto [two, jobs] = run(2);
  EXPECT_GT(jobs, 100u);
  ASSERT_EQ(one.size(), two.size());
  for (size_t k = 0; k < one.size(); ++k) {
    EXPECT_EQ(one[k].first, two[k].first) << k;
    EXPECT_EQ(one[k].second.tests, two[k].second.tests) << k;
    EXPECT_EQ(one[k].second.time_units, two[k].second.time_units) << k;
    EXPECT_EQ(one[k].second.instructions, two[k].second.instructions) << k;
  }
}

// OEIS b-files: "n a(n)" lines from the offset, comments skipped; the terms end at the first
// beyond 64 bits; a line of anything else, or an n out of order, is an error with its line.
TEST(Examples, OeisBFilesAreExamplesFromTheOffset) {
  const std::vector<Example> e =
      examples_from_bfile("# A000079 (part)\n\n0 1\n1 2\n2\t4\n 3 8 \n", "b000079.txt");
  EXPECT_EQ(e, (std::vector<Example>{{{0}, {1}}, {{1}, {2}}, {{2}, {4}}, {{3}, {8}}}));
  const std::vector<Example> cut = examples_from_bfile(
      "62 4611686018427387904\n63 9223372036854775808\n64 18446744073709551616\n", "b.txt");
  EXPECT_EQ(cut.size(), 1u);
  for (const auto& [text, message] : std::vector<std::pair<std::string, std::string>>{
           {"0 1\nx 2\n", "b.txt:2: expected 'n a(n)'"},
           {"0 1\n2 4\n", "b.txt:2: n = 2 does not follow 0"},
           {"0 1\n1 2 3\n", "b.txt:2: expected 'n a(n)'"},
           {"0 1\n1 2.5\n", "b.txt:2: a(n) ('2.5') is not an integer"},
           {"# only comments\n", "b.txt: no examples"}})
    EXPECT_NE(error_of([&] { examples_from_bfile(text, "b.txt"); }).find(message),
              std::string::npos)
        << text;
  // a family from a b-file, trained on its first terms and tested on the rest
  const std::string d = scratch("bfile");
  std::string b = "# triangular numbers\n";
  for (int n = 0; n < 30; ++n)
    b += std::to_string(n) + " " + std::to_string(n * (n + 1) / 2) + "\n";
  write(d + "/b000217.txt", b);
  write(d + "/x.toml", experiment_text("exact_stack = true\nfile = \"b000217.txt\"\ntrain = 6"));
  const Experiment x = load_experiment(d + "/x.toml");
  Searcher s(x);
  TaskResult last;
  while (!s.finished()) last = s.solve_next();
  EXPECT_TRUE(last.solved);
  EXPECT_EQ(last.held_out_total, 24u);
  EXPECT_EQ(last.held_out_passed, 24u) << x.language().format(last.program);
}

// OEIS's stripped and names files: one problem per sequence, named by its A-number, described by
// its name, its terms n -> a(n) from the offset; bad lines are errors with their line.
TEST(Examples, OeisStrippedFilesGiveOneProblemPerSequence) {
  const std::vector<Sequence> q = sequences_from_stripped(
      "# OEIS Stripped file\nA000027 ,1,2,3,4,\n\nA000079 ,1,2,4,9223372036854775808,5,\n",
      "stripped");
  ASSERT_EQ(q.size(), 2u);
  EXPECT_EQ(q[0].anumber, "A000027");
  EXPECT_EQ(q[0].terms, (std::vector<Value>{1, 2, 3, 4}));
  EXPECT_EQ(q[1].terms, (std::vector<Value>{1, 2, 4}));  // up to the first beyond 64 bits
  for (const auto& [text, message] : std::vector<std::pair<std::string, std::string>>{
           {"A000027 1,2,3,\n", "stripped:1: expected 'ANNNNNN ,a0,a1,...,'"},
           {"A27 ,1,2,\n", "stripped:1: expected"},
           {"# x\nA000027 ,1,x,\n", "stripped:2: A000027: term 2 ('x') is not an integer"},
           {"A000027 ,1,,2,\n", "term 2 ('') is not an integer"},
           {"A000027 ,99999999999999999999,\n", "A000027: no term fits in 64 bits"},
           {"# nothing\n", "stripped: no sequences"}})
    EXPECT_NE(error_of([&] { sequences_from_stripped(text, "stripped"); }).find(message),
              std::string::npos)
        << text;
  const std::map<std::string, std::string> names =
      names_from_file("# OEIS names\nA000027 The positive integers.\n", "names");
  EXPECT_EQ(names.at("A000027"), "The positive integers.");
  EXPECT_NE(error_of([] { names_from_file("27 x\n", "names"); }).find("names:1: expected"),
            std::string::npos);

  const std::string d = scratch("stripped");
  std::string stripped = "# OEIS Stripped file\n", names_text = "# OEIS Names\n";
  const auto add = [&](const std::string& a, const std::string& name, auto f) {
    stripped += a + " ,";
    for (int n = 0; n < 12; ++n) stripped += std::to_string(f(n)) + ",";
    stripped += "\n";
    names_text += a + " " + name + "\n";
  };
  add("A005408", "The odd numbers: a(n) = 2*n + 1.", [](int n) { return 2 * n + 1; });
  add("A000290", "The squares: a(n) = n^2.", [](int n) { return n * n; });
  add("A000027", "The positive integers.", [](int n) { return n + 1; });
  write(d + "/seq/stripped", stripped);
  write(d + "/seq/names", names_text);
  write(d + "/x.toml",
        experiment_text("exact_stack = true\nproblems_file = \"seq/stripped\"\nnames_file = "
                        "\"seq/names\"\nsequences = [\"A000290\", \"A000027\"]\noffsets = { "
                        "A000027 = 1 }\ntrain = 5\ntest = 4"));
  const Experiment x = load_experiment(d + "/x.toml");
  const Examples& e = examples_of(x);
  EXPECT_EQ(x.families[0].first, 1);
  EXPECT_EQ(x.families[0].last, 2);  // the two chosen, in their order
  EXPECT_EQ(e.instance_label(1), "A000290");
  EXPECT_EQ(e.instance_description(2), "The positive integers.");
  EXPECT_EQ(e.tapes(2).size(), 5u);
  EXPECT_EQ(e.held_out(2).size(), 4u);
  // A000027 from its offset 1: a(1) = 1, so n -> n
  EXPECT_EQ(e.example(e.tapes(2)[0]), (Example{{1}, {1}}));
  EXPECT_EQ(e.example(e.held_out(1).back()), (Example{{8}, {64}}));
  EXPECT_EQ(x.data_files.size(), 2u);
  const std::vector<TaskResult> r = solve_all(x);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].name, "examples A000290");
  EXPECT_EQ(r[0].description, "The squares: a(n) = n^2.");
  for (const TaskResult& t : r) {
    EXPECT_TRUE(t.solved) << t.name;
    EXPECT_EQ(t.held_out_passed, 4u) << t.name << ": " << x.language().format(t.program);
  }
  EXPECT_EQ(task_json(x.language(), r[0])["description"], "The squares: a(n) = n^2.");
  // sequences and offsets name only sequences of the file
  for (const char* bad : {"sequences = [\"A999999\"]", "offsets = { A999999 = 1 }"}) {
    write(d + "/y.toml",
          experiment_text(std::string("problems_file = \"seq/stripped\"\ntrain = 5\n") + bad));
    EXPECT_NE(error_of([&] { load_experiment(d + "/y.toml"); }).find("A999999 is not in"),
              std::string::npos)
        << bad;
  }
}

// The Program Synthesis Benchmark's JSON files (PSB1): inputs in order, a vector as its elements
// then its length, a boolean 1/0, printed integers as a vector, other strings as classes shared by
// a problem's files; gzipped files are read as they ship.
TEST(Examples, Psb1FilesAreExamplesByTheSuitesRules) {
  const std::vector<std::vector<Example>> e = examples_from_psb1(
      {{"{\"input1\":[3,-4],\"input2\":7,\"output1\":\"small\",\"output2\":true}\n"
        "\n{\"input1\":[],\"input2\":0,\"output1\":\"large\",\"output2\":false}\n",
        "train.json"},
       {"{\"input2\":1,\"input1\":[9],\"output2\":true,\"output1\":\"\"}\n", "test.json"}});
  ASSERT_EQ(e.size(), 2u);
  // classes of output1 over both files, in byte order: "" 0, "large" 1, "small" 2
  EXPECT_EQ(e[0], (std::vector<Example>{{{3, -4, 2, 7}, {2, 1}}, {{0, 0}, {1, 0}}}));
  EXPECT_EQ(e[1], (std::vector<Example>{{{9, 1, 1}, {0, 1}}}));
  // a printing problem's output: integers one a line, then their count ("" is none)
  const auto printed = examples_from_psb1(
      {{"{\"input1\":17,\"output1\":\"4\\n16\"}\n{\"input1\":2,\"output1\":\"\"}\n"
        "{\"input1\":-482,\"output1\":\"2\\n8\\n-4\"}\n",
        "p.json"}})[0];
  EXPECT_EQ(printed,
            (std::vector<Example>{{{17}, {4, 16, 2}}, {{2}, {0}}, {{-482}, {2, 8, -4, 3}}}));
  for (const auto& [text, message] : std::vector<std::pair<std::string, std::string>>{
           {"{\"in\":1,\"output1\":2}\n", "x.json:1: key 'in' is no inputN or outputN"},
           {"{\"input2\":1,\"output1\":2}\n", "x.json:1: the inputs are not input1..input1"},
           {"{\"input1\":1}\n", "x.json:1: no output1"},
           {"{\"input1\":1,\"output1\":2}\n{\"input1\":1,\"output2\":2}\n",
            "x.json:2: the outputs are not output1..output1"},
           {"{\"input1\":1,\"output1\":2}\n{\"input1\":1,\"input2\":1,\"output1\":2}\n",
            "x.json:2: its keys differ"},
           {"{\"input1\":1,\"output1\":2}\n{\"input1\":[1],\"output1\":2}\n",
            "x.json:2: 'input1' is [1], of another type than on x.json:1"},
           {"{\"input1\":\"a\",\"output1\":2}\n", "string inputs are not read"},
           {"{\"input1\":1.5,\"output1\":2}\n", "'input1' must be an integer, a boolean"},
           {"{\"input1\":[[1]],\"output1\":2}\n", "must be integers"},
           {"[1, 2]\n", "x.json:1: a PSB1 example must be an object"},
           {"{\"input1\":1,\n", "x.json:1: invalid JSON"},
           {"\n", "x.json: no examples"}})
    EXPECT_NE(error_of([&] {
                examples_from_psb1({{text, "x.json"}});
              }).find(message),
              std::string::npos)
        << text;
  // gzip, as the suite ships its files: {"input1":[3,4],"output1":true}
  const std::string gz(
      "\x1f\x8b\x08\x00\x00\x00\x00\x00\x02\xff\xab\x56\xca\xcc\x2b\x28\x2d\x31\x54\xb2\x8a\x36"
      "\xd6\x31\x89\xd5\x51\xca\x2f\x2d\x81\xf0\x4b\x8a\x4a\x53\x6b\xb9\x00\x17\xba\xa0\xe7\x20\x00"
      "\x00\x00",
      47);
  EXPECT_EQ(gunzip(gz, "g", 1 << 20), "{\"input1\":[3,4],\"output1\":true}\n");
  EXPECT_NE(error_of([&] { gunzip(gz.substr(0, 30), "g", 1 << 20); }).find("g: not a whole gzip"),
            std::string::npos);
  EXPECT_NE(error_of([&] { gunzip(gz, "g", 8); }).find("g: more than 0 MiB once decompressed"),
            std::string::npos);
  const std::string d = scratch("psb1");
  write(d + "/psb/mirror-edge.json.gz", gz);
  write(d + "/psb/mirror-random.json", "{\"input1\":[5],\"output1\":false}\n");
  write(d + "/x.toml", experiment_text("file = \"psb/mirror-edge.json.gz\"\ntest_file = "
                                       "\"psb/mirror-random.json\""));
  const Experiment x = load_experiment(d + "/x.toml");
  EXPECT_EQ(examples_of(x).config().examples,
            (std::vector<Example>{{{3, 4, 2}, {1}}, {{5, 1}, {0}}}));
  EXPECT_EQ(examples_of(x).held_out(1).size(), 1u);
  EXPECT_EQ(x.data_files[0].text, gz);  // the run directory keeps the file as it was
}

// A run of many separate problems keeps only the current one's tapes, and its memory estimate
// says so.
TEST(Examples, ManyProblemsNeedTheTapesOfOne) {
  std::string problems = "problems = [";
  for (int k = 0; k < 50; ++k)
    problems += std::string(k ? ", " : "") + "{ examples = [{ in = 1, out = " + std::to_string(k) +
                " }, { in = 2, out = " + std::to_string(k + 1) + " }] }";
  const Experiment x = parse_experiment(experiment_text(problems + "]"), "inline");
  EXPECT_EQ(x.tasks().size(), 100u);  // 50 tasks of two tapes each
  EXPECT_EQ(estimate_memory(x, 1, 0).tapes, 2u);
  EXPECT_EQ(estimate_memory(x, 2, 0).tapes, 6u);  // the driver and two workers
}

// A program that reads its own code sees in the search only the tokens generated so far: its
// solution is run again whole on the task's examples, and the task says how many it fails so.
// `c0 getq c0` leaves [c0, getq, 0] in the search (getq of program 0, the program under test, at
// its second token) and [c0, getq, c0, 0] when run whole.
TEST(Examples, AProgramThatReadsItselfIsRunWholeToo) {
  const auto text = [](const std::string& out) {
    return "name = \"self\"\n[language]\ninstructions = [\"c0\", \"getq\"]\n[search]\n"
           "max_phase = 20\n[[tasks]]\ndomain = \"examples\"\n[tasks.options]\n"
           "exact_stack = true\nexamples = [{ out = " +
           out + " }]\n";
  };
  const Language lang = parse_experiment(text("1"), "self").language();
  const Experiment x = parse_experiment(text("[" + std::to_string(lang.token("c0")) + ", " +
                                             std::to_string(lang.token("getq")) + ", 0]"),
                                        "self");
  const std::vector<TaskResult> r = solve_all(x);
  ASSERT_EQ(r.size(), 1u);
  ASSERT_TRUE(r[0].solved);
  EXPECT_EQ(x.language().format(r[0].program), "c0 getq c0");
  EXPECT_EQ(r[0].whole_failed, 1u);
  EXPECT_EQ(task_json(x.language(), r[0])["fails_when_run_whole"], 1);
  EXPECT_EQ(execute_task(x, {"c0 getq c0"}, 0, 1, 1000).solved(0, 1), 0u);
  // a program that does not read itself runs whole as in the search: nothing said
  EXPECT_EQ(solve_all(load_experiment("examples-affine"))[0].whole_failed, 0u);
}

// Every experiment shipped in experiments/ loads (with its data files beside it).
TEST(Experiments, EveryShippedExperimentLoads) {
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(OOPS_SOURCE_DIR) / "experiments")) {
    if (e.path().extension() != ".toml") continue;
    EXPECT_NO_THROW(load_experiment(e.path().string())) << e.path();
    ++n;
  }
  EXPECT_GE(n, 8u);
}

}  // namespace
}  // namespace oops
