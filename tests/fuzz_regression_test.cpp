// Replays the fuzz harnesses (tests/fuzz/fuzz_harness.hpp for the interpreter, loader_harness.hpp
// for the parsers and loaders) on the inputs the fuzzers found worth keeping
// (tests/fuzz/regressions/<target>/), on seeds, and on random bytes, so that the checks of the
// libFuzzer targets also run in every ordinary test run. A parser or loader case is kept with the
// outcome it must have (CASE.expect: "value: ..." or "error: MESSAGE"), not only "no crash".
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "fuzz/fuzz_harness.hpp"
#include "fuzz/loader_harness.hpp"

namespace oops::fuzz {
namespace {

std::string check(const std::vector<uint8_t>& v) { return check_case(v.data(), v.size()); }

TEST(FuzzHarness, SeedPrograms) {
  EXPECT_EQ(check(encode(1 | (2 << 1), 0xffff, 2, {kP5, kSolver, kHanoi})), "");
  EXPECT_EQ(check(encode(1 | (1 << 1), 0x1000, 2 | (7 << 2), {kP5, kSolver, kHanoi})), "");
  EXPECT_EQ(check(encode(2 << 1, 0x0fff, 5 << 2, {kSolver})), "");
  EXPECT_EQ(check(encode(1 << 1, 0x0fff, 0, {"defnp 2toD", "grt c2 c2", "endnp"})), "");
  EXPECT_EQ(check(encode(0, 0x00ff, 0, {"qot c1 c2 add ret qot c1 bsf"})), "");
  // large values on ds for base-relative instructions (the signed-overflow bugs fixed in
  // interpreter.cpp: base + index for bsf/bsjmp/cpnb/mvn/deln/xmnb/outb/innb/insq)
  for (const char* p :
       {"bsf", "bsjmp", "cpnb", "outb", "innb", "c1 mvn", "c0 mvn", "c1 deln", "c1 xmnb", "c1 insq",
        "defnp bsf", "defnp cpnb", "defnp outb", "c1 ex xmnb"})
    for (uint8_t big : {uint8_t{0}, uint8_t{2}, uint8_t{4}, uint8_t{1}})
      EXPECT_EQ(check(encode(0, 1000, 0, {p}, {big})), "") << p;
  EXPECT_EQ(check({}), "");
  EXPECT_EQ(check({1, 2, 3, 4}), "");
}

TEST(FuzzHarness, InvariantsCatchBrokenTapes) {
  // the invariant check is not vacuous: each of these corruptions is reported
  const Env& E = env();
  Model m(*E.lang, E.x.limits);
  for (int what = 0; what < 6; ++what) {
    Tape tp = make_task_tape(m.limits, m.lang.max_token(), E.x.families[1].domain, 3);
    init_task_tape(tp, 34, E.x.initial_pattern(m.lang, 1));
    ASSERT_EQ(invariants(tp, 34), "");
    switch (what) {
      case 0:
        tp.init_set(Tape::DP, m.limits.ds + 1);
        break;
      case 1:
        tp.init_set(tp.pat0(0) + 1 + 5, 7);
        break;  // numerator without its sum
      case 2:
        tp.init_set(tp.dom0() + Hanoi::top(tp, 2), 1);
        break;  // a disk from nowhere
      case 3:
        tp.init_set(tp.cs0(), 36);
        break;  // ip beyond qp+1
      case 4:
        tp.init_set(Tape::QUOTE, 2);
        break;
      case 5:
        tp.init_set(Tape::CURP, 1);
        break;
    }
    EXPECT_NE(invariants(tp, 34), "") << what;
  }
}

TEST(FuzzHarness, FoundInputs) {
  const std::filesystem::path dir =
      std::filesystem::path(OOPS_SOURCE_DIR) / "tests" / "fuzz" / "regressions" / "interpreter";
  ASSERT_TRUE(std::filesystem::is_directory(dir));
  int n = 0;
  for (const auto& f : std::filesystem::directory_iterator(dir)) {
    if (!f.is_regular_file() || f.path().filename().string().front() == '.') continue;
    std::ifstream in(f.path(), std::ios::binary);
    std::vector<uint8_t> v((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(check(v), "") << f.path();
    ++n;
  }
  EXPECT_GT(n, 0);
}

TEST(FuzzHarness, RandomInputs) {
  std::mt19937_64 rng(2024);
  std::uniform_int_distribution<int> byte(0, 255), len(4, 200);
  for (int k = 0; k < 3000; ++k) {
    std::vector<uint8_t> v(static_cast<size_t>(len(rng)));
    for (uint8_t& b : v) b = static_cast<uint8_t>(byte(rng));
    // mostly tokens that matter, fewer segment breaks
    for (size_t i = 5; i < v.size(); ++i)
      if (v[i] >= 0xF0 && byte(rng) < 200) v[i] = static_cast<uint8_t>(v[i] % 73);
    const std::string e = check(v);
    ASSERT_EQ(e, "") << "input " << k;
  }
}

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(LoaderFuzz, FoundInputs) {
  const std::filesystem::path root =
      std::filesystem::path(OOPS_SOURCE_DIR) / "tests" / "fuzz" / "regressions";
  int n = 0;
  for (const char* target :
       {"experiment", "program", "decl", "checkpoint", "checkpoint_raw", "summary"}) {
    if (!std::filesystem::is_directory(root / target)) continue;
    for (const auto& f : std::filesystem::directory_iterator(root / target)) {
      const std::string name = f.path().filename().string();
      if (!f.is_regular_file() || name.front() == '.' || f.path().extension() == ".expect")
        continue;
      const std::filesystem::path expect = f.path().string() + ".expect";
      ASSERT_TRUE(std::filesystem::exists(expect)) << expect;
      std::string want = read_file(expect);
      while (!want.empty() && want.back() == '\n') want.pop_back();
      EXPECT_EQ(to_string(run_case(target, read_file(f.path()))), want) << f.path();
      ++n;
    }
  }
  EXPECT_GT(n, 0);
}

// The seeds scripts/fuzz.sh starts the targets from are values.
TEST(LoaderFuzz, Seeds) {
  const std::filesystem::path dir = std::filesystem::path(OOPS_SOURCE_DIR) / "experiments";
  for (const auto& f : std::filesystem::directory_iterator(dir)) {
    if (f.path().extension() != ".toml") continue;
    // an experiment that reads a data file beside it (the examples domain's file = ...) is one
    // without the file in the fuzz target, which has its text only: an error naming the file
    const bool reads_a_file = !load_experiment(f.path().string()).data_files.empty();
    const Outcome o = experiment_case(read_file(f.path()));
    EXPECT_EQ(o.kind, reads_a_file ? Outcome::ERROR : Outcome::VALUE)
        << f.path() << ": " << to_string(o);
  }
  // symmetry n = 3 (as oops exec -e symmetry -n 3), and fz declared as c1 c2 add
  EXPECT_EQ(to_string(program_case(std::string(1, 2 << 2) + kSolver)),
            "value: 5 tokens, solved, 167 units");
  EXPECT_EQ(to_string(decl_case(std::string(1, '\0') + "c1 c2 add")),
            "value: 74 tokens, fz at 1..3; 1 tokens, asks for a token, 46 units");
}

// Random text in each target: never a bug.
TEST(LoaderFuzz, RandomInputs) {
  std::mt19937_64 rng(2025);
  const std::string alphabet = "decl(-1, 0)fz c1 c2 add qot ret\n[]{}=\"\\,.:#0123456789abcxyz";
  std::uniform_int_distribution<size_t> pick(0, alphabet.size() - 1), len(0, 80);
  for (int k = 0; k < 2000; ++k) {
    std::string s(len(rng), ' ');
    for (char& c : s) c = alphabet[pick(rng)];
    for (const char* target : {"experiment", "program", "decl", "checkpoint", "summary"}) {
      const Outcome o = run_case(target, s);
      ASSERT_NE(o.kind, Outcome::BUG) << target << ": " << s << ": " << o.text;
    }
  }
}

}  // namespace
}  // namespace oops::fuzz
