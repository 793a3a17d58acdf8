// The examples domain (docs/domains.md, "The examples domain"): its goal test and cost, the stack
// and exact_stack options, the three ways to give examples and their errors, the run directory's
// copy of a data file, and a family solved by the search.
#include "domains/examples/examples.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "domains/registry.hpp"
#include "run/exec.hpp"
#include "run/run.hpp"
#include "run/summary.hpp"
#include "run/text.hpp"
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
// lines after [tasks.options]) and instances 1..n.
std::string experiment_text(const std::string& options, int n = 3,
                            const std::string& variant = "universal") {
  return "name = \"t\"\n"
         "[language]\n"
         "instructions = [\"c0\", \"c1\", \"c2\", \"c3\", \"inc\", \"dec\", \"by2\", \"add\", "
         "\"sub\", \"mul\", \"div\", \"powr\", \"up\", \"ex\", \"del\", \"toD\", \"fromD\"]\n"
         "[search]\nvariant = \"" +
         variant + "\"\nmax_phase = 30\n" + "[[tasks]]\ndomain = \"examples\"\ninstances = [1, " +
         std::to_string(n) + "]\n" + "[tasks.options]\n" + options + "\n";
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
  const Examples d({{{{5}, {1, 2, 3}}}, false, false, {}});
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
  const Examples d({{{{5}, {1, 2}}}, false, true, {}});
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
  const Examples d({{{{4, 6}, {10}}}, true, false, {}});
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

// The search finds programs that end right on every example of the family at once (the examples
// experiments shipped: 2n + 1, 2^n, n^2, the triangle numbers), and each is right on examples it
// never saw.
TEST(Examples, TheSearchFindsProgramsThatEndRightOnEveryExample) {
  for (const auto& [name, want] : std::vector<std::pair<std::string, std::string>>{
           {"examples-affine", "by2 inc"}, {"examples-square", "up mul"}}) {
    const Experiment x = load_experiment(name);
    Searcher s(x);
    std::vector<TaskResult> r;
    while (!s.finished()) r.push_back(s.solve_next());
    ASSERT_FALSE(r.empty()) << name;
    for (const TaskResult& t : r) EXPECT_TRUE(t.solved) << name << " " << t.index;
    EXPECT_EQ(x.language().format(r.back().program), want) << name;
  }
  // right on inputs beyond the examples
  const Experiment unseen = parse_experiment(
      experiment_text("exact_stack = true\nexamples = [{ in = 1000, out = 2001 }, { in = -7, out = "
                      "-13 }]",
                      2),
      "inline");
  for (int64_t n : {1, 2})
    EXPECT_EQ(execute_programs(unseen, {"by2 inc"}, 0, n, 100).stop, Stop::SOLVED);
}

TEST(Examples, InlineJsonlAndCsvGiveTheSameExamples) {
  const std::string d = scratch("forms");
  const std::vector<Example> expected = {{{3}, {7}}, {{-2, 5}, {1}}, {{}, {4, -9}}};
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
      {"stack = \"ds\"", "give 'examples' or 'file'"},
      {"file = \"e.csv\"\nexamples = [{ out = 1 }]", "not both"},
      {"file = \"../e.csv\"", "must be a relative path inside the experiment's folder"},
      {"file = \"" + d + "/e.csv\"", "must be a relative path inside the experiment's folder"},
      {"file = \"e.tsv\"", "must end in .jsonl, .csv or .txt"},
      {"file = \"missing.csv\"", "missing.csv: cannot read (No such file or directory)"},
      {"file = 3", "'file' must be a string"},
      {"examples = [{ out = 1 }]\nstack = \"DS\"", "'stack' must be \"ds\" or \"Ds\""},
      {"examples = [{ out = 1 }]\nexact_stack = 1", "'exact_stack' must be true or false"},
      {"examples = [{ out = 1 }]\nmode = \"prefix\"", "unknown examples option 'mode'"},
      {"examples = [{ out = 1 }, { in = 2 }]", "example 2: an example needs 'out'"},
      {"examples = []", "'examples': no examples"},
      {"examples = { in = 1, out = 2 }", "'examples' must be an array"},
      {"examples = [{ in = 1, out = 2 }, 7]", "example 2: an example must be a table"},
  };
  for (const auto& [options, message] : cases) {
    write(d + "/x.toml", experiment_text(options, 1));
    const std::string e = error_of([&] { load_experiment(d + "/x.toml"); });
    EXPECT_NE(e.find(message), std::string::npos) << options << " -> " << e;
    EXPECT_EQ(e.rfind(d + "/x.toml:", 0), 0u) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  // instances beyond the examples, inputs that ds cannot hold, and no options at all
  EXPECT_NE(error_of([] {
              parse_experiment(experiment_text("examples = [{ out = 1 }, { out = 2 }]", 3), "i");
            }).find("instance 3 is no example (there are 2: 1..2)"),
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

// The universal variant (the paper's "task k: all examples up to k"): the search ends with the
// shortest program that maps every example, by2 inc, after prolongations of a first program that
// only fitted the first examples.
TEST(Examples, SearchFindsTheGeneralAffineProgram) {
  const Experiment x = load_experiment("examples-affine");
  Searcher s(x);
  std::vector<TaskResult> r;
  while (!s.finished()) r.push_back(s.solve_next());
  ASSERT_EQ(r.size(), 8u);
  for (const TaskResult& t : r) EXPECT_TRUE(t.solved) << t.index;
  const Language lang = x.language();
  EXPECT_EQ(lang.format(r.back().program), "by2 inc");
  // derived: it is 2n + 1 with the input consumed, so it solves every example on its own
  for (int64_t n = 1; n <= 8; ++n)
    EXPECT_EQ(execute_programs(x, {"by2 inc"}, 0, n, 100).stop, Stop::SOLVED) << n;
  // and the first task's program, two tokens long, fits example 1 only (1 -> 3)
  EXPECT_EQ(r[0].program.size(), 2u);
  EXPECT_EQ(r[0].search, "fresh");
}

// The newest variant ("instance k is example k" alone): fresh programs need only solve the newest
// example. Example 1 wants [15], example 2 [1], with no inputs. The universal ring asks a fresh
// program for both, which takes many tokens, so a prolongation of the first program (up div:
// 15 / 15) wins; the newest ring takes the fresh one-token c1, which leaves [1] on example 1 too.
TEST(Examples, NewestVariantTestsFreshProgramsOnTheNewestExampleOnly) {
  // the state reading of the goal: the variants are about tasks solved at some moment
  const std::string ex =
      "goal_at = \"every_instruction\"\nexact_stack = true\nexamples = [{ out = 15 }, { out = 1 }]";
  auto run = [&](const std::string& variant, const std::string& options) {
    const Experiment x = parse_experiment(experiment_text(options, 2, variant), "inline");
    Searcher s(x);
    std::vector<TaskResult> r;
    while (!s.finished()) r.push_back(s.solve_next());
    EXPECT_EQ(r.size(), 2u);
    const std::string program = x.language().format(r.back().program);
    EXPECT_EQ(execute_programs(x, {program}, 0, 2, 1000).stop, Stop::SOLVED) << program;
    return std::pair(r.back(), execute_programs(x, {program}, 0, 1, 1000).stop);
  };
  const auto [universal, universal_on_1] = run("universal", ex);
  EXPECT_EQ(universal.search, "prolongation");
  EXPECT_EQ(universal_on_1, Stop::SOLVED);
  const auto [newest, newest_on_1] = run("newest", ex);
  EXPECT_EQ(newest.search, "fresh");
  EXPECT_EQ(newest.program.size(), 1u);
  EXPECT_NE(newest_on_1, Stop::SOLVED);
  // a function (goal at the end) is searched on every example so far in both halves, whatever
  // the variant: its program ends right on example 1 too (inc, 3 -> 4, would not)
  const std::string function = "examples = [{ in = 2, out = 4 }, { in = 3, out = 4 }]";
  const auto [newest_f, newest_f_on_1] = run("newest", function);
  EXPECT_EQ(newest_f_on_1, Stop::SOLVED);
}

TEST(Examples, RunDirectoryKeepsTheDataFileForResume) {
  const std::string d = scratch("resume");
  write(d + "/exp/data/sq.jsonl",
        "{\"in\": 2, \"out\": 4}\n{\"in\": 3, \"out\": 9}\n{\"in\": 5, \"out\": 25}\n");
  write(d + "/exp/x.toml", experiment_text("file = \"data/sq.jsonl\"\nexact_stack = true", 3));
  const Experiment x = load_experiment(d + "/exp/x.toml");
  RunOptions opt;
  opt.out_dir = d + "/run";
  opt.quiet = true;
  opt.max_tasks = 1;
  run_experiment(x, opt);
  EXPECT_TRUE(fs::exists(d + "/run/data/sq.jsonl"));
  // the original may change or go: the run has its copy
  fs::remove_all(d + "/exp");
  opt.max_tasks = 3;  // beyond the run's own --tasks 1
  resume_experiment(d + "/run", opt);
  const nlohmann::json summary = read_summary(d + "/run");
  ASSERT_EQ(summary["tasks"].size(), 3u);
  EXPECT_EQ(summary["tasks"][2]["expected"], (std::vector<Value>{25}));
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

// Held-out examples: never searched, each found program is run on them, and the run says how
// many it got right. "rest" holds out the examples after the family's instances; test = [...]
// and test_file give them apart.
TEST(Examples, HeldOutExamplesSayWhetherAProgramGeneralizes) {
  const std::string examples =
      "exact_stack = true\nexamples = [{ in = 1, out = 3 }, { in = 2, out = 5 }, "
      "{ in = 3, out = 7 }, { in = 10, out = 21 }, { in = -4, out = -7 }]\n";
  auto solve = [](const Experiment& x) {
    Searcher s(x);
    std::vector<TaskResult> r;
    while (!s.finished()) r.push_back(s.solve_next());
    return r;
  };
  const Experiment rest =
      parse_experiment(experiment_text(examples + "test = \"rest\"", 3), "inline");
  const std::vector<TaskResult> r = solve(rest);
  ASSERT_EQ(r.size(), 3u);
  // task 1 fits 1 -> 3 alone (c2 add): wrong on 10 and -4; then 2n + 1, right on both
  EXPECT_EQ(r[0].held_out_total, 2u);
  EXPECT_EQ(r[0].held_out_passed, 0u);
  EXPECT_EQ(rest.language().format(r[2].program), "by2 inc");
  EXPECT_EQ(r[2].held_out_passed, 2u);
  EXPECT_EQ(task_json(rest.language(), r[0])["held_out"],
            (nlohmann::json{{"passed", 0}, {"total", 2}}));
  EXPECT_EQ(held_out_text(0, 2), "generalizes 0/2 (not general)");
  EXPECT_EQ(held_out_text(2, 2), "generalizes 2/2");
  // no held-out examples: nothing said
  EXPECT_EQ(solve(parse_experiment(experiment_text(examples, 3), "inline"))[2].held_out_total, 0u);
  // given inline, and in a file
  const Experiment inline_test = parse_experiment(
      experiment_text(examples + "test = [{ in = 100, out = 201 }, { in = 7, out = 14 }]", 3),
      "inline");
  const std::vector<TaskResult> ri = solve(inline_test);
  EXPECT_EQ(ri[2].held_out_total, 2u);
  EXPECT_EQ(ri[2].held_out_passed, 1u);  // 7 -> 14 is no 2n + 1
  const std::string d = scratch("heldout");
  write(d + "/t.csv", "in,out\n100,201\n7,15\n-50,-99\n");
  write(d + "/x.toml", experiment_text(examples + "test_file = \"t.csv\"", 3));
  const std::vector<TaskResult> rf = solve(load_experiment(d + "/x.toml"));
  EXPECT_EQ(rf[2].held_out_total, 3u);
  EXPECT_EQ(rf[2].held_out_passed, 3u);
  // the options' errors
  for (const std::string& bad :
       {"test = 5", "test = \"all\"", "test = \"rest\"\ntest_file = \"t.csv\""})
    EXPECT_NE(error_of([&] {
                parse_experiment(experiment_text(examples + bad, 3), "inline");
              }).find("test"),
              std::string::npos)
        << bad;
}

// Problems in sequence: with [search] unsolved = "next_family" a family given up is reported so
// and the next family is searched, with the code frozen so far; with "stop" (the default) the run
// ends there.
TEST(Examples, AnUnsolvedFamilyIsPassedOverWhenAsked) {
  // family 1: no inputs, outputs 15 then 1: no program ends with both (the same tape each time)
  const std::string families =
      "[[tasks]]\ndomain = \"examples\"\ninstances = [1, 2]\n"
      "options = { exact_stack = true, examples = [{ out = 15 }, { out = 1 }] }\n"
      "[[tasks]]\ndomain = \"examples\"\ninstances = [1, 3]\n"
      "options = { exact_stack = true, examples = [{ in = 1, out = 3 }, { in = 2, out = 5 }, "
      "{ in = 7, out = 15 }] }\n";
  auto run = [&](const std::string& unsolved) {
    const Experiment x = parse_experiment(
        "name = \"seq\"\n[language]\ninstructions = [\"c1\", \"c2\", \"c3\", \"inc\", \"by2\", "
        "\"add\", \"mul\", \"up\"]\n[search]\nmax_phase = 16\n" +
            unsolved + families,
        "inline");
    Searcher s(x);
    std::vector<TaskResult> r;
    while (!s.finished()) r.push_back(s.solve_next());
    return std::pair(r, x.language());
  };
  // family 1 is given up (within 2^16 neither 15 nor then 1 from nothing)
  const auto [stopped, lang_a] = run("");
  ASSERT_FALSE(stopped.empty());
  EXPECT_FALSE(stopped.back().solved);
  EXPECT_EQ(stopped.back().task.family, 0u);  // the run ended in family 1
  const auto [passed, lang] = run("unsolved = \"next_family\"\n");
  ASSERT_EQ(passed.size(), stopped.size() + 3);  // the same, then the next family's three tasks
  EXPECT_FALSE(passed[stopped.size() - 1].solved);
  for (size_t k = stopped.size(); k < passed.size(); ++k) {
    EXPECT_TRUE(passed[k].solved) << k;
    EXPECT_EQ(passed[k].task.family, 1u);
  }
  EXPECT_EQ(lang.format(passed.back().program), "by2 inc");
  EXPECT_THROW(parse_experiment("name = \"seq\"\n[language]\ninstructions = [\"c1\"]\n[search]\n"
                                "unsolved = \"skip\"\n" +
                                    families,
                                "inline"),
               Error);
}

// A function family's search split over threads (tasks that end right wait out of the ring in
// every worker's replay too) is the sequential one.
TEST(Examples, AtEndGoalsSearchTheSameOnThreads) {
  const Experiment x = load_experiment("examples-triangle");
  auto run = [&](int threads) {
    Searcher s(x);
    if (threads > 1) {
      s.set_threads(threads);
      s.set_parallel_grain(1e-3, 1000);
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
  write(d + "/x.toml",
        experiment_text("exact_stack = true\nfile = \"b000217.txt\"\ntest = \"rest\"", 6));
  const Experiment x = load_experiment(d + "/x.toml");
  Searcher s(x);
  TaskResult last;
  while (!s.finished()) last = s.solve_next();
  EXPECT_TRUE(last.solved);
  EXPECT_EQ(last.held_out_total, 24u);
  EXPECT_EQ(last.held_out_passed, 24u) << x.language().format(last.program);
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
