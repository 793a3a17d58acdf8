// The declared option schema (machine/options.hpp): every domain's options are read by it, so its
// refusals are the ones an experiment's author sees.
#include "machine/options.hpp"

#include <gtest/gtest.h>

namespace oops {
namespace {

struct Inner {
  int steps = 5;
};
struct Config {
  int64_t k = 1;
  double speed = 0.5;
  std::string model = "m";
  bool exact = false;
  int mode = 0;
  Inner inner;
};

const OptionSchema<Config>& schema() {
  using C = Config;
  static const OptionSchema<C> s(
      "toy",
      {integer_option<C>(
           "k", 0, 10, [](C & c) -> auto& { return c.k; }, "k"),
       number_option<C>(
           "speed", "greater than 0", [](double x) { return x > 0; },
           [](C & c) -> auto& { return c.speed; }, "speed"),
       text_option<C>(
           "model", [](C & c) -> auto& { return c.model; }, "model"),
       flag_option<C>(
           "exact", [](C & c) -> auto& { return c.exact; }, "exact"),
       choice_option<C, int>(
           "mode", {{"a", 1}, {"b", 2}, {"c", 3}}, [](C & c) -> auto& { return c.mode; }, "mode"),
       integer_option<C>(
           "steps", 1, 100, [](C & c) -> auto& { return c.inner.steps; }, "nested")});
  return s;
}

std::string refusal(const nlohmann::json& table) {
  Config c;
  try {
    schema().read(table, c);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(Options, ReadIntoTheirFieldsNestedOrNot) {
  Config c;
  schema().read(
      {{"k", 7}, {"speed", 2}, {"model", "x"}, {"exact", true}, {"mode", "b"}, {"steps", 40}}, c);
  EXPECT_EQ(c.k, 7);
  EXPECT_EQ(c.speed, 2.0);
  EXPECT_EQ(c.model, "x");
  EXPECT_TRUE(c.exact);
  EXPECT_EQ(c.mode, 2);
  EXPECT_EQ(c.inner.steps, 40);
  Config untouched;
  schema().read(nlohmann::json::object(), untouched);
  EXPECT_EQ(untouched.k, 1);  // what is not given keeps its default
}

TEST(Options, RefusalsNameTheOptionAndItsKind) {
  EXPECT_EQ(refusal({{"k", 11}}), "toy option 'k' must be an integer in 0..10");
  EXPECT_EQ(refusal({{"k", 1.5}}), "toy option 'k' must be an integer in 0..10");
  EXPECT_EQ(refusal({{"speed", 0}}), "toy option 'speed' must be a number greater than 0");
  EXPECT_EQ(refusal({{"speed", "fast"}}), "toy option 'speed' must be a number greater than 0");
  EXPECT_EQ(refusal({{"model", 3}}), "toy option 'model' must be a string");
  EXPECT_EQ(refusal({{"exact", 1}}), "toy option 'exact' must be true or false");
  EXPECT_EQ(refusal({{"mode", "d"}}), "toy option 'mode' must be \"a\", \"b\" or \"c\"");
  EXPECT_EQ(refusal({{"steps", 0}}), "toy option 'steps' must be an integer in 1..100");
  EXPECT_EQ(refusal({{"wings", 2}}),
            "unknown toy option 'wings' (k, speed, model, exact, mode, steps)");
  EXPECT_EQ(refusal(nlohmann::json::array({1})), "toy options must be a table");
  EXPECT_EQ(std::string(schema().unknown("x", "a, b").what()),
            "unknown toy option 'x' (a, b, k, speed, model, exact, mode, steps)");
}

}  // namespace
}  // namespace oops
