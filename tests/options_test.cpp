// The declared option schema (machine/options.hpp): every domain's options are read by it, so its
// refusals are the ones an experiment's author sees.
#include "machine/options.hpp"

#include <gtest/gtest.h>

#include <map>

#include "domains/registry.hpp"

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

TEST(Options, DescribedWithTheirDefaults) {
  const Config defaults;
  const std::vector<OptionInfo> d = schema().describe(&defaults);
  ASSERT_EQ(d.size(), 6u);
  EXPECT_EQ(d[0].name, "k");
  EXPECT_EQ(d[0].default_value, "1");
  EXPECT_EQ(d[1].default_value, "0.5");
  EXPECT_EQ(d[2].default_value, "\"m\"");
  EXPECT_EQ(d[3].default_value, "false");
  EXPECT_EQ(d[4].default_value, "");  // 0 is none of the words
  EXPECT_EQ(d[5].default_value, "5");
  EXPECT_EQ(schema().describe(nullptr)[0].default_value, "");
}

// `oops options snake` lists what the snake's configure() reads, with the snake's own defaults;
// an option it lists is one configure() takes.
TEST(Options, TheSnakesOptionsAreWhatItsConfigureReads) {
  const Domain* snake = find_domain("snake");
  ASSERT_NE(snake, nullptr);
  const std::vector<OptionInfo> options = snake->options();
  ASSERT_GE(options.size(), 16u);
  auto find = [&](const std::string& name) -> const OptionInfo* {
    for (const OptionInfo& o : options)
      if (o.name == name) return &o;
    return nullptr;
  };
  ASSERT_NE(find("k"), nullptr);
  EXPECT_EQ(find("k")->default_value, "100");
  EXPECT_EQ(find("k")->kind, "an integer in 0..1000000000");
  EXPECT_EQ(find("goal")->default_value, "\"walk\"");
  EXPECT_EQ(find("position")->default_value, "{ site = \"nose\" }");
  EXPECT_EQ(find("tumble")->default_value, "\"hinges\"");
  for (const OptionInfo& o : options) {
    if (o.name == "model" || o.name == "mjcf" || o.name == "axis") continue;  // need a model
    nlohmann::json table = nlohmann::json::object();
    // the default written back is accepted (custom ones as they are shown are TOML, not JSON)
    if (o.name == "position" || o.name == "tumble") continue;
    table[o.name] = nlohmann::json::parse(o.default_value);
    EXPECT_NO_THROW(snake->configure(table, "")) << o.name << " = " << o.default_value;
  }
  EXPECT_TRUE(find_domain("hanoi")->options().empty());
}

// The examples domain lists the keys of its table's top level, with its defaults where it has them;
// `name` belongs to a table of `problems` and is not among them.
TEST(Options, TheExamplesOptionsAreItsTopLevelKeys) {
  const std::vector<OptionInfo> options = find_domain("examples")->options();
  std::map<std::string, std::string> defaults;
  for (const OptionInfo& o : options) defaults[o.name] = o.default_value;
  EXPECT_EQ(defaults.count("name"), 0u);
  EXPECT_EQ(defaults.count("problems_file"), 1u);
  EXPECT_EQ(defaults["stack"], "\"ds\"");
  EXPECT_EQ(defaults["exact_stack"], "false");
  EXPECT_EQ(defaults["goal_at"], "\"end\"");
  EXPECT_EQ(defaults["offset"], "0");
}

}  // namespace
}  // namespace oops
