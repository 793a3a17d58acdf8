// The MPI backend under mpirun (docs/cluster.md): a run on several ranks, with phases split
// finely so that ranks > 0 really search, has exactly the sequential run's summary; a run
// checkpointed under one number of ranks resumes under another to the same summary; ranks that
// disagree on the experiment are refused before anything is written. Built and registered only
// when CMake found MPI (tests/CMakeLists.txt).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../comparable_summary.hpp"
#include "../shell.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kOops = OOPS_BINARY;
// every phase split, into many jobs, so that small experiments send jobs to every rank
const std::string kFine = " --split-budget 1 --split-fraction 0.01";

std::string mpirun(int ranks) {
  return std::string(OOPS_MPIEXEC) + " --allow-run-as-root --oversubscribe -n " +
         std::to_string(ranks) + " ";
}

class Cluster : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("oops-cluster-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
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
// other Try invocation) keep the sequential summary.
TEST_F(Cluster, PartsGivenOnEveryRankGiveTheSequentialSummary) {
  run(kOops + " run symmetry --tasks 6 -q --out " + path("seq"));
  run("OOPS_STRESS_PARTS=1 " + mpirun(3) + kOops + " run symmetry --tasks 6 -q --threads 2 --out " +
      path("parts") + kFine);
  EXPECT_EQ(summary("parts"), summary("seq"));
  const nlohmann::json e = finished("parts");
  EXPECT_GT(e.value("parts", 0), 100) << e.dump();
  EXPECT_GT(e.value("parts_from_other_ranks", 0), 100) << e.dump();
}

TEST_F(Cluster, ACheckpointOfThreeRanksResumesUnderTwoAndUnderOne) {
  run(kOops + " run symmetry --tasks 8 -q --out " + path("seq"));
  run(mpirun(3) + kOops + " run symmetry --tasks 3 -q --out " + path("r") + kFine);
  run(mpirun(2) + kOops + " resume " + path("r") + " --tasks 6 -q" + kFine);
  run(kOops + " resume " + path("r") + " --tasks 8 -q");
  EXPECT_EQ(summary("r"), summary("seq"));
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
      std::string(OOPS_MPIEXEC) + " --allow-run-as-root --oversubscribe -n 1 " + kOops + " run " +
      path("a.toml") + " -q --out " + path("x") + " : -n 1 " + kOops + " run " + path("b.toml") +
      " -q --out " + path("x") + " 2>&1");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("rank 1 of 2 loaded another experiment"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(path("x")));
}

}  // namespace
