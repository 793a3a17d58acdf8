// Functions given by input/output examples (docs/domains.md, "The examples domain"): task k is
// problem k, one tape per training example, each with the example's inputs on ds (or Ds); a
// program solves it when it ends with each example's outputs on top of the stack. The examples
// come from the experiment file or from files beside it (JSONL, CSV, OEIS b-files, or OEIS's
// stripped and names files for many problems).
#pragma once

#include <map>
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

// A problem: examples[train_first..] to learn from (its task's tapes), then examples held out to
// judge the program found (never searched), as indices into ExamplesConfig::examples.
struct Problem {
  std::string name;         // e.g. "A000045", or "" (the task is then named by its index)
  std::string description;  // e.g. the OEIS name, or ""
  size_t train_first = 0, train_count = 0, test_first = 0, test_count = 0;
  bool operator==(const Problem&) const = default;
};

struct ExamplesConfig {
  // every example of every problem; a tape set up for instance k holds example k (1-based)
  std::vector<Example> examples;
  bool on_Ds = false;        // inputs and outputs on Ds instead of ds
  bool exact_stack = false;  // the stack must hold the outputs and nothing below them
  std::vector<DataFile> files;
  GoalTiming goal_timing = GoalTiming::AT_END;
  // the problems, task k being problem k; none: one problem that learns from every example
  std::vector<Problem> problems;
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
  std::vector<OptionInfo> options() const override;
  void check_limits(const Limits& limits) const override;
  void check_instance(int64_t n) const override;
  std::vector<int64_t> tapes(int64_t n) const override;
  bool separate_instances() const override { return true; }
  int64_t instance_count() const override { return static_cast<int64_t>(problems_.size()); }
  std::string instance_label(int64_t n) const override;
  std::string instance_description(int64_t n) const override;
  void init(Tape& tp, int64_t n) const override;
  bool solved(const Tape& tp, Time* cost) const override;
  // a function: its answer is what the program leaves when it ends (option goal_at, default
  // "end"; "every_instruction" tests as a state goal, the reading before functions were judged so)
  GoalTiming goal_timing() const override { return config_.goal_timing; }
  nlohmann::json results(const Tape& tp) const override;
  std::vector<int64_t> held_out(int64_t n) const override;

  const ExamplesConfig& config() const { return config_; }
  // example k (1-based): the one a tape set up for instance k holds
  const Example& example(int64_t k) const { return config_.examples[static_cast<size_t>(k - 1)]; }
  // problem n (1-based), which check_instance accepted
  const Problem& problem(int64_t n) const { return problems_[static_cast<size_t>(n - 1)]; }

 private:
  ExamplesConfig config_;
  std::vector<Problem> problems_;  // config_.problems, or the one problem of every example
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

// The Program Synthesis Benchmark's (PSB1) JSON files of one problem, read together: one object a
// line, {"input1": ..., "output1": ...}. Inputs are pushed in order, outputs expected in order;
// an integer is itself, a boolean 1 or 0, a vector its elements then its length, a string of
// integers one a line (a printing problem's output) those integers then their count, and any other
// string a class: the distinct strings of the key over all the files, in byte order, are 0..k-1
// (docs/domains.md, "The examples domain"). One list of examples per file, in order.
struct PsbFile {
  std::string text, name;
};
std::vector<std::vector<Example>> examples_from_psb1(const std::vector<PsbFile>& files);
// The bytes a gzip (or zlib) stream `bytes` holds; an Error naming `file` if it is not whole or
// holds more than max_bytes.
std::string gunzip(const std::string& bytes, const std::string& file, size_t max_bytes);

// A sequence of an OEIS `stripped` file: its A-number and its terms.
struct Sequence {
  std::string anumber;
  std::vector<Value> terms;
};
// OEIS's `stripped` file: lines "A000045 ,0,1,1,2,3,5," ('#' comments and empty lines skipped);
// the terms of a sequence end at the first that does not fit in 64 bits.
std::vector<Sequence> sequences_from_stripped(const std::string& text, const std::string& file);
// OEIS's `names` file: lines "A000045 Fibonacci numbers: ...", as A-number -> name.
std::map<std::string, std::string> names_from_file(const std::string& text,
                                                   const std::string& file);

}  // namespace oops
