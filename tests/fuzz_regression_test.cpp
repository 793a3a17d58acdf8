// Replays the fuzz harness (tests/fuzz/fuzz_harness.hpp) on the inputs the fuzzer found worth
// keeping (tests/fuzz/regressions/*), on the seed programs, and on random bytes, so that the
// checks of the libFuzzer target also run in every ordinary test run.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "fuzz/fuzz_harness.hpp"

namespace oops::fuzz {
namespace {

std::vector<uint8_t> encode(uint8_t b0, uint16_t budget, uint8_t b3,
                            const std::vector<std::string>& segments,
                            const std::vector<uint8_t>& extra = {}) {
  const Language& lang = *env().lang;
  std::vector<uint8_t> v = {b0, static_cast<uint8_t>(budget & 0xff),
                            static_cast<uint8_t>(budget >> 8), b3,
                            static_cast<uint8_t>(extra.size())};
  for (uint8_t b : extra) v.push_back(b);
  for (size_t k = 0; k < segments.size(); ++k) {
    if (k) v.push_back(0xF0);
    for (Token z : lang.parse(segments[k])) v.push_back(static_cast<uint8_t>(z - 1));
  }
  return v;
}

std::string check(const std::vector<uint8_t>& v) { return check_case(v.data(), v.size()); }

const char* kP5 =
    "defnp 2toD grt c2 c2 endnp boostq delD delD bsf 2toD fromD delD delD delD fromD bsf by2 "
    "bsf by2 fromD delD delD fromD cpnb bsf";
const char* kSolver = "defnp c1 calltp c2 endnp";
const char* kHanoi = "c3 dec boostq defnp c4 calltp c3 c5 calltp endnp";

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
      std::filesystem::path(OOPS_SOURCE_DIR) / "tests" / "fuzz" / "regressions";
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

}  // namespace
}  // namespace oops::fuzz
