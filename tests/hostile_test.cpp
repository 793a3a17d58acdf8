// The threat model's probe (docs/reliability.md, "Threat model"): experiment files, data files,
// models and run directories from someone else, and a user who runs two commands at once or kills
// one. Each case is a reproducer of something that once went wrong, or a family of inputs around
// one: nothing executes, no link is followed, no run is lost, no error quotes more than it may.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "comparable_summary.hpp"
#include "core/safe_text.hpp"
#include "domains/registry.hpp"
#include "scratch.hpp"
#include "shell.hpp"

namespace oops {
namespace {

namespace fs = std::filesystem;
using oops_test::listing;
using oops_test::run_shell;
using oops_test::Scratch;
using oops_test::ShellResult;
using oops_test::slurp;

const std::string kOops = OOPS_BINARY;

// symmetry.toml with its name line replaced by `name_line`, cut to `tasks` tasks of its family
std::string symmetry_named(const std::string& name_line) {
  std::string t = slurp(fs::path(OOPS_SOURCE_DIR) / "experiments/symmetry.toml");
  const size_t at = t.find("name = \"symmetry\"");
  t.replace(at, std::string("name = \"symmetry\"").size(), name_line);
  return t;
}

// 1. The published reproducer: a newline in the name ended a gnuplot string and ran the next line.
TEST(Hostile, NoTextOfAnExperimentOrRunFileRunsACommand) {
  Scratch s("gnuplot");
  const std::string pwned = (s.path / "PWNED").string();
  s.file("evil.toml", symmetry_named("name = \"x\\nsystem(\\\"touch " + pwned + "\\\")\\n#\""));
  ShellResult r = s.sh(kOops + " run evil.toml --tasks 1 --out R -q");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("'name' holds a control character"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(s.path / "R"));

  // the same through a summary.json edited by hand, and every quote gnuplot knows
  ASSERT_EQ(s.sh(kOops + " run symmetry --tasks 2 --out S -q").code, 0);
  const nlohmann::json original = nlohmann::json::parse(slurp(s.path / "S/summary.json"));
  for (const std::string& name :
       {"x\nsystem('touch " + pwned + "')\n#", "x' . system('touch " + pwned + "') . '",
        "x\" . system(\"touch " + pwned + "\") . \"", "`touch " + pwned + "`",
        "x'\rsystem('touch " + pwned + "')", "@ARG0 \\' $(touch " + pwned + ")"}) {
    nlohmann::json j = original;
    j["experiment"]["name"] = name;
    j["tasks"][0]["touch" + std::string(1, name[1]) + "_m"] = 1.5;  // a result key too
    std::ofstream(s.path / "S/summary.json") << j.dump();
    r = s.sh(kOops + " plot S");
    EXPECT_FALSE(fs::exists(pwned)) << name << ": " << r.out;
    if (has_control_character(name)) {
      EXPECT_EQ(r.code, 2) << name;  // oops never writes one: the summary was edited
      continue;
    }
    EXPECT_EQ(r.code, 0) << name << ": " << r.out;
    // what reached the script: no quote of any kind, no backquote, no line end from the data
    const std::string gp = slurp(s.path / "S/plots/plots.gp");
    for (size_t at = gp.find("set title '"); at != std::string::npos;
         at = gp.find("set title '", at + 1)) {
      const size_t close = gp.find('\'', at + 11);
      const std::string label = gp.substr(at + 11, close - at - 11);
      EXPECT_EQ(label.find_first_of("\"`\\$@"), std::string::npos) << label;
    }
    r = s.sh(kOops + " report S");
    EXPECT_EQ(r.code, 0) << r.out;
    EXPECT_FALSE(fs::exists(pwned)) << name;
  }
}

// The loader takes no control character in any key or string (program text keeps its tabs and
// line ends), and says where it is in one line.
TEST(Hostile, ExperimentTextsHoldNoControlCharacter) {
  const std::string base = symmetry_named("name = \"t\"");
  const std::vector<std::pair<std::string, std::string>> edits = {
      {"name = \"t\"", "name = \"t\\u001b[31m\""},
      {"name = \"t\"", "name = \"t\\u0085\""},  // C1: NEL
      {"description = \"", "description = \"two\\nlines "},
      {"name = \"t\"", "name = \"t\"\n\"a\\tb\" = 1"},
      {"domain = \"symmetry\"", "domain = \"symmetry\\u0000\""},
  };
  for (const auto& [from, to] : edits) {
    std::string t = base;
    t.replace(t.find(from), from.size(), to);
    try {
      parse_experiment(t, "x.toml");
      ADD_FAILURE() << "accepted " << to;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("control character"), std::string::npos) << e.what();
      EXPECT_FALSE(has_control_character(e.what())) << e.what();
    }
  }
  // a declaration across lines, with tabs, is program text
  std::string t = base;
  t.replace(t.find("declare = ["), 11, "declare = [\"decl(-1, -1,\\tmine,\\n  c1 c2 ret)\",");
  EXPECT_NO_THROW(parse_experiment(t, "x.toml"));
}

// Hostile texts in every text an experiment has: each loads or is one line of error, valid
// UTF-8, of bounded length; none crashes or hangs. Then a name full of shell metacharacters runs.
TEST(Hostile, HostileTextsInEveryFieldAreOneLineErrorsOrLoad) {
  const std::string base = symmetry_named("name = \"t\"");
  const std::vector<std::string> hostile = {"$(touch pwned)",
                                            "`id`",
                                            "'; rm -rf / #",
                                            "\\\\x00",
                                            "\\u00ff\\u00fe",
                                            "\\uFFFD",
                                            std::string(100000, 'a'),
                                            "../../../etc/passwd",
                                            "/dev/zero",
                                            "%s%n%x",
                                            "\\u202e"};
  const std::vector<std::string> fields = {"name = \"@\"", "description = \"@\"",
                                           "[language]\ninstructions = [\"@\"]",
                                           "[[tasks]]\ndomain = \"@\"\ninstances = [1, 2]"};
  for (const std::string& field : fields)
    for (const std::string& h : hostile) {
      std::string text = field;
      text.replace(text.find('@'), 1, h);
      std::string t = base;
      if (field.rfind("name", 0) == 0)
        t.replace(t.find("name = \"t\""), 10, text);
      else
        t = text + "\n" + t;
      try {
        parse_experiment(t, "x.toml");
      } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_FALSE(has_control_character(what)) << what;
        EXPECT_LT(what.size(), 400u + h.size()) << field;
        for (size_t k = 0; k < what.size(); ++k)
          if (static_cast<unsigned char>(what[k]) >= 0x80) {
            const size_t n = utf8_letter_length(what, k);
            ASSERT_GT(n, 0u) << "not UTF-8 at " << k << ": " << what.substr(0, 200);
            k += n - 1;
          }
      }
    }
  // a run named with shell metacharacters: its directory exists, nothing ran
  Scratch s("meta");
  s.file("m.toml", symmetry_named("name = \"$(touch pwned);`touch pwned2`|x\""));
  ShellResult r = s.sh(kOops + " run m.toml --tasks 1 -q --out 'a $(touch pwned3) b'");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(s.path / "a $(touch pwned3) b" / "summary.json"));
  EXPECT_EQ(s.sh(kOops + " plot 'a $(touch pwned3) b'").code, 0);
  for (const char* p : {"pwned", "pwned2", "pwned3"}) EXPECT_FALSE(fs::exists(s.path / p)) << p;
}

// 2. Links: a data file, a folder on its path, and a run directory's files are read or written as
// themselves only, and an error quotes no more of a file than a short printable excerpt.
TEST(Hostile, NoLinkIsFollowed) {
  Scratch s("links");
  const std::string secret = s.file("secret/shadow", "root:$6$SECRETHASH:19000:0:99999:7:::\n");
  // the examples family with a CSV file
  const std::string csv_experiment =
      "name = \"e\"\n[language]\ninstructions = [\"c1\", \"inc\"]\n[[tasks]]\n"
      "domain = \"examples\"\ninstances = [1, 1]\noptions = { file = \"ex.csv\" }\n";
  s.file("exp/e.toml", csv_experiment);
  fs::create_symlink(secret, s.path / "exp/ex.csv");
  ShellResult r = s.sh(kOops + " run exp/e.toml -q --out R");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("is a symbolic link"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("SECRETHASH"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("root"), std::string::npos) << r.out;
  // a folder of the data file's path that is a link
  s.file("exp2/e.toml", csv_experiment.substr(0, csv_experiment.find("ex.csv")) + "d/ex.csv\" }\n");
  s.file("real/ex.csv", "in,out\n1,2\n");
  fs::create_symlink(s.path / "real", s.path / "exp2/d");
  r = s.sh(kOops + " run exp2/e.toml -q --out R");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("exp2/d: is a symbolic link"), std::string::npos) << r.out;
  // the file itself, not a link, whose header is the secret: a short printable excerpt at most
  s.file("exp3/e.toml", csv_experiment);
  s.file("exp3/ex.csv", slurp(secret) + std::string(5000, 'x') + "\x1b[2J\n");
  r = s.sh(kOops + " run exp3/e.toml -q --out R");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_LT(r.out.size(), 300u) << r.out;
  EXPECT_EQ(r.out.find('\x1b'), std::string::npos);

  // a run directory whose files link elsewhere
  ASSERT_EQ(s.sh(kOops + " run symmetry --tasks 2 -q --out run").code, 0);
  const fs::path run = s.path / "run";
  const std::string target = s.file("elsewhere/log", "mine\n");
  fs::remove(run / "events.jsonl");
  fs::create_symlink(target, run / "events.jsonl");
  r = s.sh(kOops + " resume run --tasks 3 -q");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("events.jsonl: is a symbolic link"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(target), "mine\n");
  fs::remove(run / "events.jsonl");
  fs::create_directories(s.path / "elsewhere/plots");
  fs::create_directory_symlink(s.path / "elsewhere/plots", run / "plots");
  r = s.sh(kOops + " plot run");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("plots: is a symbolic link"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_empty(s.path / "elsewhere/plots"));
  fs::remove(run / "plots");
  // each with the commands that read it: none reads through the link
  for (const auto& [name, cmd] : std::vector<std::pair<std::string, std::string>>{
           {"checkpoint.json", "resume run --tasks 3 -q"},
           {"experiment.toml", "resume run --tasks 3 -q"},
           {"experiment.toml", "show run"},
           {"experiment.toml", "report run"},
           {"summary.json", "show run"},
           {"summary.json", "plot run"}}) {
    const std::string kept = slurp(run / name);
    const std::string copy = s.file("elsewhere/" + name, kept);
    fs::remove(run / name);
    fs::create_symlink(copy, run / name);
    r = s.sh(kOops + " " + cmd);
    EXPECT_EQ(r.code, 2) << name << ", " << cmd << ": " << r.out;
    EXPECT_NE(r.out.find(name + ": is a symbolic link"), std::string::npos)
        << name << ", " << cmd << ": " << r.out;
    fs::remove(run / name);
    std::ofstream(run / name) << kept;
  }
  // a link planted at a temporary file's name is replaced, never written through
  fs::create_symlink(target, run / "checkpoint.json.tmp");
  EXPECT_EQ(s.sh(kOops + " resume run --tasks 3 -q").code, 0);
  EXPECT_EQ(slurp(target), "mine\n");
}

// 3. Two runs into one --out at once: exactly one wins and finishes; the other is refused.
TEST(Hostile, TwoRunsIntoOneDirectoryAtOnceOneWins) {
  Scratch s("race");
  const std::string ref = "ref";
  ASSERT_EQ(s.sh(kOops + " run symmetry --tasks 3 -q --out " + ref).code, 0);
  const nlohmann::json want =
      oops_test::comparable(nlohmann::json::parse(slurp(s.path / ref / "summary.json")));
  for (int k = 0; k < 4; ++k) {
    const std::string d = "D" + std::to_string(k);
    const ShellResult r =
        s.sh("(" + kOops + " run symmetry --tasks 3 -q --out " + d +
             " >/dev/null 2>e1; echo $? > c1) & " + kOops + " run symmetry --tasks 3 -q --out " +
             d + " >/dev/null 2>e2; echo $? > c2; wait; cat c1 c2");
    EXPECT_TRUE(r.out == "0\n2\n" || r.out == "2\n0\n")
        << r.out << slurp(s.path / "e1") << slurp(s.path / "e2");
    EXPECT_EQ(oops_test::comparable(nlohmann::json::parse(slurp(s.path / d / "summary.json"))),
              want);
  }
}

// 4. A kill -9 at any instant of a run's start leaves either no run directory (a new run makes
// it) or one that resume continues, to the summary of an uninterrupted run; nothing else is left.
TEST(Hostile, AKillAtAnyInstantOfTheStartLosesNothing) {
  Scratch s("kill");
  ASSERT_EQ(s.sh(kOops + " run symmetry --tasks 3 -q --out ref").code, 0);
  const nlohmann::json want =
      oops_test::comparable(nlohmann::json::parse(slurp(s.path / "ref/summary.json")));
  const std::string d = (s.path / "K").string();
  // kills every 1.5 ms at first, then ever further apart, until one comes after the run ended:
  // the whole start is covered however fast this machine (or a sanitizer build) is
  int absent = 0, present = 0;
  bool ended_first = false;
  for (int us = 0, k = 0; !ended_first && k < 120; ++k, us += std::max(1500, us / 8)) {
    fs::remove_all(d);
    const pid_t pid =
        oops_test::spawn_quiet({kOops, "run", "symmetry", "--tasks", "3", "-q", "--out", d});
    ASSERT_GE(pid, 0);
    std::this_thread::sleep_for(std::chrono::microseconds(us));
    int status = 0;
    ended_first = waitpid(pid, &status, WNOHANG) == pid;
    if (!ended_first) {
      kill(pid, SIGKILL);
      oops_test::wait_for(pid);
    }
    const bool there = fs::exists(d);
    (there ? present : absent) += 1;
    const ShellResult r =
        there ? s.sh(kOops + " resume K -q") : s.sh(kOops + " run symmetry --tasks 3 -q --out K");
    ASSERT_EQ(r.code, 0) << "killed after " << us << " us: " << r.out;
    EXPECT_EQ(oops_test::comparable(nlohmann::json::parse(slurp(fs::path(d) / "summary.json"))),
              want)
        << us;
  }
  EXPECT_TRUE(ended_first);
  for (const auto& e : fs::directory_iterator(s.path))
    EXPECT_NE(e.path().filename().string().rfind(".oops-new-", 0), 0u) << e.path();
  EXPECT_GT(absent, 0);  // the kills fell on both sides of the directory's appearance
  EXPECT_GT(present, 0);
}

// 6. A run that fails before it has searched anything leaves no run directory (or the empty one
// it was given, as it was); what can be checked before (the robot lands) is checked first.
TEST(Hostile, ARunThatNeverStartedLeavesNothing) {
  Scratch s("nostart");
  std::string model = slurp(fs::path(OOPS_SOURCE_DIR) / "models/snake3.xml");
  const std::string step = "timestep=\"0.005\"";
  ASSERT_NE(model.find(step), std::string::npos);
  std::string snake = slurp(fs::path(OOPS_SOURCE_DIR) / "experiments/snake.toml");
  const size_t opt = snake.find("domain = \"snake\"");
  ASSERT_NE(opt, std::string::npos);
  snake.insert(opt + std::string("domain = \"snake\"").size(),
               "\noptions = { model = \"bad.xml\" }");
  s.file("x/snake.toml", snake);
  for (const char* timestep : {"1000", "0", "-0.01"}) {
    std::string m = model;
    m.replace(m.find(step), step.size(), std::string("timestep=\"") + timestep + "\"");
    s.file("x/bad.xml", m);
    ShellResult r = s.sh(kOops + " run x/snake.toml --tasks 1 -q --out D");
    EXPECT_EQ(r.code, 2) << timestep << ": " << r.out;
    EXPECT_FALSE(fs::exists(s.path / "D")) << timestep << ": " << r.out;
    fs::create_directories(s.path / "E");
    r = s.sh(kOops + " run x/snake.toml --tasks 1 -q --out E");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_TRUE(fs::is_directory(s.path / "E") && fs::is_empty(s.path / "E")) << timestep;
  }
}

// 7. The small ones of the probe.
TEST(Hostile, ArgumentsAndRunFilesThatMeanNothingAreRefused) {
  Scratch s("small");
  for (const char* arg : {"--split-fraction nan", "--split-budget nan", "--split-fraction inf",
                          "--split-budget -inf", "--out ''", "--job-log ''"}) {
    const ShellResult r = s.sh(kOops + " run symmetry --tasks 1 -q " + arg);
    EXPECT_EQ(r.code, 2) << arg << ": " << r.out;
  }
  EXPECT_FALSE(fs::exists(s.path / "runs"));
  // a language of no instruction searches nothing to 2^50
  s.file("none.toml",
         "name = \"n\"\n[language]\ninstructions = []\n[[tasks]]\n"
         "domain = \"symmetry\"\ninstances = [1, 1]\n");
  ShellResult r = s.sh(kOops + " run none.toml -q --out N");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("none.toml:3: 'instructions' is empty"), std::string::npos) << r.out;
  // a start whose max_tasks is no count is not "no limit"
  fs::create_directories(s.path / "dead");
  std::ofstream(s.path / "dead/experiment.toml")
      << slurp(fs::path(OOPS_SOURCE_DIR) / "experiments/symmetry.toml");
  std::ofstream(s.path / "dead/events.jsonl")
      << "{\"event\":\"run_started\",\"experiment\":\"symmetry\",\"max_tasks\":\"2\"}\n";
  r = s.sh(kOops + " resume dead -q");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("events.jsonl:1: run_started: 'max_tasks'"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(s.path / "dead/checkpoint.json"));

  // a report written elsewhere writes nothing into the run directory
  ASSERT_EQ(s.sh(kOops + " run symmetry --tasks 2 -q --out R").code, 0);
  const auto before = listing(s.path / "R");
  fs::create_directories(s.path / "out");
  r = s.sh(kOops + " report R --out out/r.html");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(s.path / "out/r.html"));
  EXPECT_EQ(listing(s.path / "R"), before);
  EXPECT_EQ(listing(s.path / "out").size(), 1u);
  // a drawing folder left by a killed oops plot goes with the next plot
  fs::create_directories(s.path / "R/.plots-drawing-AbCdEf");
  std::ofstream(s.path / "R/.plots-drawing-AbCdEf/tasks.tsv") << "half";
  ASSERT_EQ(s.sh(kOops + " plot R").code, 0);
  EXPECT_FALSE(fs::exists(s.path / "R/.plots-drawing-AbCdEf"));
  // a failing gnuplot: the message names no folder that is gone
  s.file("bin/gnuplot",
         "#!/bin/sh\necho '\"plots.gp\" line 3: undefined variable: x' >&2\nexit 1\n");
  fs::permissions(s.path / "bin/gnuplot", fs::perms::owner_all);
  r = s.sh("PATH=\"$PWD/bin:$PATH\" " + kOops + " plot R");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("plots.gp\" line 3: undefined variable"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find(".plots-drawing"), std::string::npos) << r.out;
}

// 5 and 8: forged and truncated run files are refused with one line and leave the directory
// as it was (the forged checkpoints one by one are in RunDir.ResumeRefusesACheckpoint...).
TEST(Hostile, TruncatedRunFilesAreRefusedAndChangeNothing) {
  Scratch s("truncated");
  ASSERT_EQ(s.sh(kOops + " run symmetry --tasks 2 -q --out R").code, 0);
  for (const char* name : {"checkpoint.json", "summary.json", "experiment.toml"}) {
    const std::string kept = slurp(s.path / "R" / name);
    // resume reads the checkpoint and the experiment; show the summary
    const std::string cmd =
        std::string(name) == "summary.json" ? kOops + " show R" : kOops + " resume R --tasks 3 -q";
    for (size_t cut : {size_t{0}, size_t{1}, kept.size() / 3, kept.size() / 2, kept.size() - 2}) {
      std::ofstream(s.path / "R" / name, std::ios::binary) << kept.substr(0, cut);
      const auto before = listing(s.path / "R");
      const ShellResult r = s.sh(cmd);
      EXPECT_EQ(r.code, 2) << name << " cut at " << cut << ": " << r.out;
      EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
      EXPECT_EQ(listing(s.path / "R"), before) << name << " cut at " << cut;
    }
    std::ofstream(s.path / "R" / name, std::ios::binary) << kept;
  }
  EXPECT_EQ(s.sh(kOops + " resume R --tasks 3 -q").code, 0);
}

}  // namespace
}  // namespace oops
