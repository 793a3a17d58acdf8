// The oops command line (apps/oops/main.cpp), run as a separate process.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "shell.hpp"

namespace {

using Result = oops_test::ShellResult;

// Runs the oops binary with `args` (already shell-quoted); captures stdout, or only stderr.
Result oops(const std::string& args, bool stderr_only = false) {
  return oops_test::run_shell(std::string("'") + OOPS_BINARY + "' " + args +
                              (stderr_only ? " 2>&1 >/dev/null" : " 2>/dev/null"));
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> v;
  std::istringstream in(s);
  std::string l;
  while (std::getline(in, l)) v.push_back(l);
  return v;
}

const char* kSolver = "'defnp c1 calltp c2 endnp'";
const std::string kHanoiRun =
    "'defnp 2toD grt c2 c2 endnp boostq delD delD bsf 2toD fromD delD delD delD fromD bsf by2 bsf "
    "by2 "
    "fromD delD delD fromD cpnb bsf | defnp c1 calltp c2 endnp | c3 dec boostq defnp c4 calltp c3 "
    "c5 "
    "calltp endnp'";

TEST(Cli, ExecJsonSolved) {
  Result r = oops(std::string("exec -e symmetry -n 1 --json ") + kSolver);
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_EQ(lines(r.out).size(), 1u) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["outcome"], "solved");
  EXPECT_TRUE(j["reason"].is_null());
  EXPECT_EQ(j["time_units"], 103);
  EXPECT_EQ(j["steps"], 51);
  EXPECT_EQ(j["start"], 34);
  EXPECT_EQ(j["domain"], "symmetry");
  EXPECT_EQ(j["instance"], 1);
  EXPECT_EQ(j["Ds"], nlohmann::json::parse("[0, 1, 2]"));
}

TEST(Cli, ExecJsonHanoiMoves) {
  Result r = oops("exec -e hanoi -n 4 --json " + kHanoiRun);
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["outcome"], "solved");
  EXPECT_EQ(j["moves"], 15);
  EXPECT_EQ(j["domain"], "hanoi");
  EXPECT_EQ(j["time_units"], 770);
  // --domain picks the other family of the same experiment
  r = oops(std::string("exec -e hanoi --domain symmetry -n 2 --json ") + kSolver);
  ASSERT_EQ(r.code, 0) << r.out;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["domain"], "symmetry");
  EXPECT_EQ(j["time_units"], 133);
}

TEST(Cli, ExecJsonOtherOutcomes) {
  // halted, with its reason
  Result r = oops("exec -e hanoi -n 3 --json 'c3 dec boostq defnp c4 calltp c3 c5 calltp endnp'");
  EXPECT_EQ(r.code, 1);
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["outcome"], "halted");
  ASSERT_TRUE(j["reason"].is_string());
  EXPECT_NE(j["reason"].get<std::string>().find("boostq"), std::string::npos);
  EXPECT_EQ(j["moves"], 0);
  EXPECT_EQ(j["steps"], 3);
  // out of time: never more than the limit
  r = oops(std::string("exec -e symmetry -n 3 --max-time 50 --json ") + kSolver);
  EXPECT_EQ(r.code, 1);
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["outcome"], "out of time");
  EXPECT_TRUE(j["reason"].is_null());
  EXPECT_LE(j["time_units"].get<int64_t>(), 50);
  EXPECT_GE(j["time_units"].get<int64_t>(), 40);
  // ended: the program asks for a token beyond its end
  r = oops("exec -e symmetry -n 2 --json 'defnp 2toD'");
  EXPECT_EQ(r.code, 1);
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["outcome"], "ended");
}

TEST(Cli, TraceHasOneLinePerInstruction) {
  Result r = oops(std::string("exec -e symmetry -n 1 --trace ") + kSolver);
  ASSERT_EQ(r.code, 0);
  std::vector<std::string> all = lines(r.out);
  ASSERT_FALSE(all.empty());
  EXPECT_NE(all[0].find("IP"), std::string::npos);  // the header
  const std::regex row(R"(^\s*(ds)?(\d+)\s+(\d+)\s+(\S+))");
  std::vector<std::smatch> rows;
  std::vector<std::string> kept;
  for (size_t k = 1; k < all.size(); ++k) {
    std::smatch m;
    if (std::regex_search(all[k], m, row)) kept.push_back(all[k]);
  }
  ASSERT_EQ(kept.size(), 51u) << r.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(kept[0], m, row));
  EXPECT_EQ(m[1].str(), "");
  EXPECT_EQ(m[2].str(), "34");
  EXPECT_EQ(m[3].str(), "71");
  EXPECT_EQ(m[4].str(), "DEFNP");
  ASSERT_TRUE(std::regex_search(kept[1], m, row));
  EXPECT_EQ(m[2].str(), "1");  // defnp's body
  EXPECT_EQ(m[4].str(), "C0");
  // quoted tokens are marked, and tape code shows as ds addresses
  int quoted = 0, tape = 0;
  for (const std::string& l : kept) {
    quoted += l.find("(quoted)") != std::string::npos;
    tape += std::regex_search(l, m, row) && m[1].str() == "ds";
  }
  EXPECT_GT(quoted, 10);
  EXPECT_GT(tape, 5);
  // the summary after the trace
  EXPECT_NE(r.out.find("time units: 103"), std::string::npos);
  EXPECT_NE(r.out.find("instructions: 51"), std::string::npos);
  // with --json the last line is the JSON object
  r = oops(std::string("exec -e symmetry -n 1 --trace --json ") + kSolver);
  all = lines(r.out);
  ASSERT_EQ(all.size(), 53u);
  EXPECT_EQ(nlohmann::json::parse(all.back())["steps"], 51);
}

TEST(Cli, InstructionsListing) {
  Result r = oops("instructions symmetry");
  ASSERT_EQ(r.code, 0);
  std::vector<std::string> all = lines(r.out);
  ASSERT_EQ(all.size(), 2u + 73u) << r.out;
  EXPECT_NE(all[0].find("73 tokens"), std::string::npos) << all[0];
  const std::regex row(
      R"(^\s*(\d+)\s+(\S+)\s+(\S+)\s+(-?\d+|var)\s+(-?\d+|var)\s+([0-9.]+)\s+(.*)$)");
  std::smatch m;
  for (int z = 1; z <= 73; ++z) {
    ASSERT_TRUE(std::regex_search(all[1 + z], m, row)) << all[1 + z];
    EXPECT_EQ(std::stoi(m[1]), z);
  }
  auto field = [&](int z, int k) {
    std::regex_search(all[1 + z], m, row);
    return m[k].str();
  };
  EXPECT_EQ(field(1, 2), "1toD");
  EXPECT_EQ(field(1, 3), "domain");
  EXPECT_EQ(field(3, 2), "mvdsk");
  EXPECT_EQ(field(4, 2), "xAD");
  EXPECT_EQ(field(5, 2), "xSA");
  EXPECT_EQ(field(7, 2), "c1");
  EXPECT_EQ(field(8, 2), "c2");
  EXPECT_EQ(field(8, 6),
            "0.168950");  // 74 / 438 (c2 boosted by nQ, as are defnp, calltp, endnp, boostq)
  EXPECT_EQ(field(7, 6), "0.002283");   // 1 / 438
  EXPECT_EQ(field(72, 6), "0.168950");  // calltp
  EXPECT_EQ(field(71, 2), "defnp");
  EXPECT_EQ(field(71, 3), "declared");
  EXPECT_EQ(field(73, 2), "endnp");
  EXPECT_NE(field(71, 7).find("c0 toD dp2ds dec toD qot def up rt0 dec intopf cpn qot ret"),
            std::string::npos);
  // the cost column of the instructions whose cost is not 1 (docs/semantics.md)
  for (int z = 1; z <= 73; ++z) {
    const std::string name = field(z, 2), cost = field(z, 7);
    if (name == "powr") {
      EXPECT_EQ(cost, "y");
    }
    if (name == "cpn") {
      EXPECT_EQ(cost, "n");
    }
    if (name == "boostq") {
      EXPECT_EQ(cost, "program length");
    }
    if (name == "add") {
      EXPECT_EQ(cost, "1");
    }
  }
  // the Hanoi family's boosts (docs/fidelity.md): 74 / 511
  r = oops("instructions hanoi");
  all = lines(r.out);
  ASSERT_EQ(all.size(), 75u);
  EXPECT_EQ(field(9, 2), "c3");
  EXPECT_EQ(field(9, 6), "0.144814");
  EXPECT_EQ(field(7, 6), "0.001957");
}

TEST(Cli, BadProgramTextIsExitCode2AndOneLine) {
  Result r = oops("exec -e symmetry -n 1 'defnp c1 frobnicate'", true);
  EXPECT_EQ(r.code, 2);
  ASSERT_EQ(lines(r.out).size(), 1u) << r.out;
  EXPECT_NE(r.out.find("frobnicate"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.rfind("oops: ", 0), 0u) << r.out;
  // nothing on stdout
  r = oops("exec -e symmetry -n 1 'defnp c1 frobnicate'");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
}

TEST(Cli, OtherErrorsAreExitCode2) {
  Result r = oops("exec -e no_such_experiment 'c1'", true);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines(r.out).size(), 1u);
  EXPECT_NE(r.out.find("no_such_experiment"), std::string::npos);
  r = oops("exec -e symmetry --domain hanoi 'c1'", true);  // the experiment has no Hanoi tasks
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("hanoi"), std::string::npos);
  r = oops("exec -e hanoi -n 63 'c1'", true);  // not a Hanoi instance
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("63"), std::string::npos);
  r = oops("instructions no_such_experiment", true);
  EXPECT_EQ(r.code, 2);
  // usage errors (CLI11) are not successes either
  r = oops("exec 'c1'", true);
  EXPECT_NE(r.code, 0);
  r = oops("", true);
  EXPECT_NE(r.code, 0);
}

}  // namespace
