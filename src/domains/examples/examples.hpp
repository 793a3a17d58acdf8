// A task family given by input/output examples (docs/domains.md, "The examples domain"): task k
// pushes example k's inputs onto ds (or Ds) and is solved when the stack's top holds the example's
// outputs. The examples come from the experiment file or from a JSONL or CSV file beside it.
#pragma once

#include <string>
#include <vector>

#include "machine/domain.hpp"

namespace oops {

// One example: the values pushed before the run and those expected on top after it, both bottom
// first (the last value is the top of the stack).
struct Example {
  std::vector<Value> in, out;
  bool operator==(const Example&) const = default;
};

struct ExamplesConfig {
  // the examples the family's instances name (1..), then those given as test examples
  std::vector<Example> examples;
  bool on_Ds = false;        // inputs and outputs on Ds instead of ds
  bool exact_stack = false;  // the stack must hold the outputs and nothing below them
  std::vector<DataFile> files;
  GoalTiming goal_timing = GoalTiming::AT_END;
  size_t tests_from = 0;   // examples[tests_from..] are the given test examples (0: none given)
  bool test_rest = false;  // test = "rest": the examples after the family's last instance
};

class Examples final : public Domain {
 public:
  // The registered domain, without examples: every family configures its own.
  static const Examples& instance();
  explicit Examples(ExamplesConfig config = {});
  std::string name() const override { return "examples"; }
  std::shared_ptr<const Domain> configure(const nlohmann::json& options,
                                          const std::string& experiment_dir) const override;
  std::vector<DataFile> data_files() const override { return config_.files; }
  void check_limits(const Limits& limits) const override;
  void check_instance(int64_t n) const override;
  void init(Tape& tp, int64_t n) const override;
  bool solved(const Tape& tp, Time* cost) const override;
  // a function: its answer is what the program leaves when it ends (option goal_at, default
  // "end"; "every_instruction" tests as a state goal, the reading before functions were judged so)
  GoalTiming goal_timing() const override { return config_.goal_timing; }
  nlohmann::json results(const Tape& tp) const override;
  std::vector<int64_t> held_out(int64_t first, int64_t last) const override;

  const ExamplesConfig& config() const { return config_; }
  // example n (1-based), which check_instance accepted
  const Example& example(int64_t n) const { return config_.examples[static_cast<size_t>(n - 1)]; }

 private:
  ExamplesConfig config_;
};

// The readers of the three forms (example_files.cpp). Each throws Error with a one-line message:
// an inline list's names the example ("example 3: ..."), a file's "FILE:LINE: ...".
// `list`: the options' `examples`, an array of {in = ..., out = ...}.
std::vector<Example> examples_from_json(const nlohmann::json& list);
// One JSON object {"in": ..., "out": ...} per line; empty lines are skipped.
std::vector<Example> examples_from_jsonl(const std::string& text, const std::string& file);
// A header naming each column `in` or `out`, then one example per line of integers.
std::vector<Example> examples_from_csv(const std::string& text, const std::string& file);
// An OEIS b-file (bNNNNNN.txt): lines "n a(n)", n increasing by one from the sequence's offset,
// '#' comments and empty lines skipped; example k is n -> a(n). The terms end at the first that
// does not fit in 64 bits (b-files of growing sequences go far beyond): those before it are kept.
std::vector<Example> examples_from_bfile(const std::string& text, const std::string& file);

}  // namespace oops
