// The MPI backend under mpirun (docs/cluster.md): a run on several ranks, with phases split
// finely so that ranks > 0 really search, has exactly the sequential run's summary; a run
// checkpointed under one number of ranks resumes under another to the same summary; ranks that
// disagree on the experiment are refused before anything is written; a rank that dies ends the
// run with its last checkpoint whole, and the run resumes from it. Built and registered only
// when CMake found MPI (tests/CMakeLists.txt).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "../comparable_summary.hpp"
#include "../shell.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kOops = OOPS_BINARY;
// every phase split, into many jobs, so that small experiments send jobs to every rank
const std::string kFine = " --split-budget 1 --split-fraction 0.01";

class Cluster : public ::testing::Test {
 protected:
  // OpenMPI keeps a session folder per launch under its tmpdir base; each test gets its own, so
  // that launches never meet one another's (or a killed run's) folders ("File exists")
  std::string mpirun(int ranks) const {
    return std::string(OOPS_MPIEXEC) + " --allow-run-as-root --oversubscribe --mca " +
           "orte_tmpdir_base " + (dir_ / "ompi").string() + " -n " + std::to_string(ranks) + " ";
  }
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("oops-cluster-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "ompi");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // runs `cmd`, expecting exit code 0
  void run(const std::string& cmd) {
    const oops_test::ShellResult r = oops_test::run_shell(cmd + " 2>&1");
    ASSERT_EQ(r.code, 0) << cmd << "\n" << r.out;
  }
  nlohmann::json summary(const std::string& run) const {
    std::ifstream in(path(run) + "/summary.json");
    return oops_test::comparable(nlohmann::json::parse(in));
  }
  // the last run_finished event of a run directory
  nlohmann::json finished(const std::string& run) const {
    std::ifstream in(path(run) + "/events.jsonl");
    nlohmann::json last;
    for (std::string line; std::getline(in, line);) {
      const nlohmann::json e = nlohmann::json::parse(line);
      if (e.value("event", "") == "run_finished") last = e;
    }
    return last;
  }

  fs::path dir_;
};

TEST_F(Cluster, ThreeRanksGiveTheSequentialSummary) {
  run(kOops + " run symmetry --tasks 8 -q --out " + path("seq"));
  run(mpirun(3) + kOops + " run symmetry --tasks 8 -q --out " + path("n3") + kFine);
  EXPECT_EQ(summary("n3"), summary("seq"));
  const nlohmann::json e = finished("n3");
  EXPECT_EQ(e.value("ranks", 0), 3);
  EXPECT_GT(e.value("jobs_to_other_ranks", 0), 100) << e.dump();
  // ranks > 0 write nothing: the run directory holds rank 0's files only
  for (const auto& f : fs::directory_iterator(path("n3")))
    EXPECT_TRUE(f.path().filename() == "summary.json" || f.path().filename() == "events.jsonl" ||
                f.path().filename() == "experiment.toml" ||
                f.path().filename() == "checkpoint.json")
        << f.path();
}

TEST_F(Cluster, ThreadsPerRankGiveTheSequentialSummary) {
  run(kOops + " run symmetry --tasks 6 -q --out " + path("seq"));
  run(mpirun(2) + kOops + " run symmetry --tasks 6 -q --threads 2 --out " + path("n2t2") + kFine);
  EXPECT_EQ(summary("n2t2"), summary("seq"));
  EXPECT_GT(finished("n2t2").value("jobs_to_other_ranks", 0), 0);
}

// Parts of running jobs given on every rank and sent to rank 0 (OOPS_STRESS_PARTS: at every
// other Try invocation), and queued jobs that ranks give back (asked after every fourth job
// sent), keep the sequential summary.
TEST_F(Cluster, PartsGivenOnEveryRankGiveTheSequentialSummary) {
  run(kOops + " run symmetry --tasks 6 -q --out " + path("seq"));
  run("OOPS_STRESS_PARTS=1 " + mpirun(3) + kOops + " run symmetry --tasks 6 -q --threads 2 --out " +
      path("parts") + kFine);
  EXPECT_EQ(summary("parts"), summary("seq"));
  const nlohmann::json e = finished("parts");
  EXPECT_GT(e.value("parts", 0), 100) << e.dump();
  EXPECT_GT(e.value("parts_from_other_ranks", 0), 100) << e.dump();
  EXPECT_GT(e.value("jobs_given_back_by_ranks", 0), 10) << e.dump();
}

TEST_F(Cluster, ACheckpointOfThreeRanksResumesUnderTwoAndUnderOne) {
  run(kOops + " run symmetry --tasks 8 -q --out " + path("seq"));
  run(mpirun(3) + kOops + " run symmetry --tasks 3 -q --out " + path("r") + kFine);
  run(mpirun(2) + kOops + " resume " + path("r") + " --tasks 6 -q" + kFine);
  run(kOops + " resume " + path("r") + " --tasks 8 -q");
  EXPECT_EQ(summary("r"), summary("seq"));
}

// The pid of the oops process that is rank `rank` of a run writing to `out` (0: none yet): the
// launcher gives each rank OMPI_COMM_WORLD_RANK in its environment.
pid_t rank_pid(int rank, const std::string& out) {
  const std::string want = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream cmd(e.path() / "cmdline"), env(e.path() / "environ");
    std::stringstream c, v;
    c << cmd.rdbuf();
    v << env.rdbuf();
    std::string vars = v.str();
    for (char& ch : vars)
      if (ch == '\0') ch = '\n';
    if (c.str().find(out) != std::string::npos && c.str().find("oops") != std::string::npos &&
        ("\n" + vars + "\n").find("\n" + want + "\n") != std::string::npos)
      return static_cast<pid_t>(std::stol(name));
  }
  return 0;
}

bool alive(pid_t pid) { return ::kill(pid, 0) == 0; }

// A rank killed in the middle of a run ends it (the launcher aborts every rank); the run directory
// keeps its last checkpoint whole, and a resume without MPI ends as the sequential run does.
TEST_F(Cluster, ARankThatDiesLeavesTheLastCheckpointToResumeFrom) {
  run(kOops + " run symmetry --tasks 30 -q --out " + path("seq"));
  const oops_test::ShellResult started =
      oops_test::run_shell(mpirun(3) + kOops + " run symmetry --tasks 30 -q --out " + path("dead") +
                           kFine + " > " + path("dead.log") + " 2>&1 & echo $!");
  const pid_t launcher = static_cast<pid_t>(std::stol(started.out));
  // once a few tasks are checkpointed, rank 2 dies
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  pid_t victim = 0;
  while (std::chrono::steady_clock::now() < deadline && alive(launcher)) {
    std::ifstream in(path("dead") + "/checkpoint.json");
    const nlohmann::json c = nlohmann::json::parse(in, nullptr, false);
    if (!c.is_discarded() && c.contains("results") && c["results"].size() >= 3) {
      victim = rank_pid(2, path("dead"));
      if (victim != 0) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_NE(victim, 0) << "the run ended, or never checkpointed three tasks, before rank 2 could "
                          "be killed";
  ASSERT_EQ(::kill(victim, SIGKILL), 0);
  while (alive(launcher) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_FALSE(alive(launcher)) << "the launcher did not end after rank 2 died";
  // the checkpoint is whole and short of the end: the run did not finish
  std::ifstream in(path("dead") + "/checkpoint.json");
  const nlohmann::json c = nlohmann::json::parse(in, nullptr, false);
  ASSERT_FALSE(c.is_discarded());
  EXPECT_LT(c["results"].size(), 30u);
  run(kOops + " resume " + path("dead") + " --tasks 30 -q");
  EXPECT_EQ(summary("dead"), summary("seq"));
}

TEST_F(Cluster, RanksThatLoadAnotherExperimentAreRefused) {
  const std::string source = std::string(OOPS_SOURCE_DIR) + "/experiments/symmetry.toml";
  fs::copy_file(source, path("a.toml"));
  std::ifstream in(source);
  std::stringstream text;
  text << in.rdbuf() << "\n# one more line\n";
  std::ofstream(path("b.toml")) << text.str();
  // MPMD: rank 0 runs a.toml, rank 1 b.toml
  const oops_test::ShellResult r = oops_test::run_shell(
      mpirun(1) + kOops + " run " + path("a.toml") + " -q --out " + path("x") + " : -n 1 " + kOops +
      " run " + path("b.toml") + " -q --out " + path("x") + " 2>&1");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("rank 1 of 2 loaded another experiment"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(path("x")));
}

}  // namespace
