// The examples domain (docs/domains.md, "The examples domain"): task k is example k; its inputs
// are on the chosen stack when the program starts, and the goal test compares the stack's top
// with the expected outputs, costing one unit per entry it reads (at least 1), like 1^n2^n's.
#include "domains/examples/examples.hpp"

#include <filesystem>

#include "core/files.hpp"
#include "machine/exec.hpp"
#include "machine/interpreter_loop.hpp"

namespace oops {

namespace {

namespace fs = std::filesystem;

// The test, compiled into the interpreter loop: on_Ds picks the stack (ds's pointer dp lives in a
// register of the loop, so a test of ds reads registers).
template <bool on_Ds>
struct ExamplesGoal {
  static constexpr bool present = true;
  static constexpr bool reads_registers = !on_Ds;
  bool at_end;        // tested only where the program ends (GoalTiming::AT_END)
  const Cell* top;    // the stack pointer's cell: dp or Dp
  const Cell* stack;  // entry 0 of the stack (entry k is stack[k].v)
  const Value* expected;
  int64_t m;
  bool exact;
  explicit ExamplesGoal(const Tape& tp) {
    const Examples& d = static_cast<const Examples&>(*tp.domain);
    const Example& e = d.example(tp.instance);
    top = tp.cells() + (on_Ds ? Tape::DDP : Tape::DP);
    stack = tp.cells() + (on_Ds ? tp.Ds0() : tp.ds0());
    expected = e.out.data();
    m = static_cast<int64_t>(e.out.size());
    exact = d.config().exact_stack;
    at_end = d.config().goal_timing == GoalTiming::AT_END;
  }
  // from the top down, stopping at the first mismatch; the stack pointer is read for free (as
  // 1^n2^n's test reads Dp)
  GoalTest operator()(const Tape&) const {
    const int64_t p = top->v;
    if (exact && p != m) return {false, 1};
    int64_t read = 0;
    for (int64_t k = 0; k < m; ++k) {
      if (p - k < 1) return {false, read > 0 ? read : 1};
      ++read;
      if (stack[p - k].v != expected[m - 1 - k]) return {false, read};
    }
    return {true, read};
  }
};

bool flag(const nlohmann::json& v, const std::string& key) {
  if (!v.is_boolean()) throw Error("examples option '" + key + "' must be true or false");
  return v.get<bool>();
}

// The examples of option `file`, read from the experiment's folder; the file is kept as read.
std::vector<Example> examples_from_file(const std::string& name, const std::string& experiment_dir,
                                        std::vector<DataFile>* files) {
  const fs::path rel(name);
  bool below = !rel.empty() && rel.is_relative();
  for (const fs::path& part : rel) below = below && part != "..";
  if (!below)
    throw Error("examples option 'file' = '" + name +
                "' must be a relative path inside the experiment's folder (a run directory "
                "keeps a copy there)");
  const std::string ext = rel.extension().string();
  if (ext != ".jsonl" && ext != ".csv" && ext != ".txt")
    throw Error("examples option 'file' = '" + name +
                "' must end in .jsonl, .csv or .txt (an OEIS b-file)");
  const std::string path = (fs::path(experiment_dir) / rel).string();
  std::string text;
  refuse_links_below(experiment_dir, rel.string());
  if (!read_file_capped(path, kMaxExperimentFileBytes, &text, Links::REFUSE))
    throw Error(path + ": cannot read (" + std::strerror(errno) + ")");
  files->push_back({rel.generic_string(), text});
  return ext == ".jsonl" ? examples_from_jsonl(text, path)
         : ext == ".csv" ? examples_from_csv(text, path)
                         : examples_from_bfile(text, path);
}

}  // namespace

Examples::Examples(ExamplesConfig config)
    : Domain(config.on_Ds ? run_loop<ExamplesGoal<true>> : run_loop<ExamplesGoal<false>>),
      config_(std::move(config)) {}

const Examples& Examples::instance() {
  static const Examples e;
  return e;
}

std::shared_ptr<const Domain> Examples::configure(const nlohmann::json& options,
                                                  const std::string& experiment_dir) const {
  if (options.is_null() || options.empty())
    throw Error(
        "examples needs options: examples = [{ in = ..., out = ... }, ...] or file = "
        "\"NAME.jsonl\" or \"NAME.csv\"");
  if (!options.is_object()) throw Error("examples options must be a table");
  ExamplesConfig c;
  bool given = false, tests_given = false;
  std::vector<Example> tests;  // test = [...] or test_file
  for (const auto& [key, v] : options.items()) {
    if (key == "examples" || key == "file") {
      if (given) throw Error("examples: give 'examples' or 'file', not both");
      given = true;
      if (key == "examples") {
        c.examples = examples_from_json(v);
      } else {
        if (!v.is_string()) throw Error("examples option 'file' must be a string");
        c.examples = examples_from_file(v.get<std::string>(), experiment_dir, &c.files);
      }
    } else if (key == "stack") {
      if (v != "ds" && v != "Ds") throw Error("examples option 'stack' must be \"ds\" or \"Ds\"");
      c.on_Ds = v == "Ds";
    } else if (key == "exact_stack") {
      c.exact_stack = flag(v, key);
    } else if (key == "test" || key == "test_file") {
      // held-out examples: never searched, run on each program found (Domain::held_out)
      if (tests_given) throw Error("examples: give 'test' or 'test_file', not both");
      tests_given = true;
      if (key == "test" && v == "rest") {
        c.test_rest = true;
      } else if (key == "test") {
        if (!v.is_array())
          throw Error(
              "examples option 'test' must be \"rest\" or an array of {in = ..., out = ...}");
        tests = examples_from_json(v);
      } else {
        if (!v.is_string()) throw Error("examples option 'test_file' must be a string");
        tests = examples_from_file(v.get<std::string>(), experiment_dir, &c.files);
      }
    } else if (key == "goal_at") {
      if (v != "end" && v != "every_instruction")
        throw Error("examples option 'goal_at' must be \"end\" or \"every_instruction\"");
      c.goal_timing = v == "end" ? GoalTiming::AT_END : GoalTiming::AFTER_EVERY_INSTRUCTION;
    } else {
      throw Error("unknown examples option '" + key +
                  "' (examples, file, test, test_file, stack, exact_stack, goal_at)");
    }
  }
  if (!given) throw Error("examples: give 'examples' or 'file'");
  if (!tests.empty()) {
    c.tests_from = c.examples.size();
    c.examples.insert(c.examples.end(), tests.begin(), tests.end());
  }
  return std::make_shared<Examples>(std::move(c));
}

void Examples::check_limits(const Limits& limits) const {
  const int64_t cap = config_.on_Ds ? limits.Ds : limits.ds;
  for (size_t k = 0; k < config_.examples.size(); ++k)
    if (static_cast<int64_t>(config_.examples[k].in.size()) > cap)
      throw Error("example " + std::to_string(k + 1) + " has " +
                  std::to_string(config_.examples[k].in.size()) + " inputs; [limits] " +
                  (config_.on_Ds ? "Ds" : "ds") + " = " + std::to_string(cap) + " holds fewer");
}

void Examples::check_instance(int64_t n) const {
  const auto count = static_cast<int64_t>(config_.examples.size());
  if (count == 0) throw Error("examples: no examples (give options examples or file)");
  if (n < 1 || n > count)
    throw Error("examples: instance " + std::to_string(n) + " is no example (there are " +
                std::to_string(count) + ": 1.." + std::to_string(count) + ")");
}

void Examples::init(Tape& tp, int64_t n) const {
  const std::vector<Value>& in = example(n).in;
  const int64_t base = config_.on_Ds ? tp.Ds0() : tp.ds0();
  for (size_t k = 0; k < in.size(); ++k) tp.init_set(base + static_cast<int64_t>(k) + 1, in[k]);
  tp.init_set(config_.on_Ds ? Tape::DDP : Tape::DP, static_cast<Value>(in.size()));
}

bool Examples::solved(const Tape& tp, Time* cost) const {
  const GoalTest g = config_.on_Ds ? ExamplesGoal<true>(tp)(tp) : ExamplesGoal<false>(tp)(tp);
  *cost += g.cost;
  return g.solved;
}

std::vector<int64_t> Examples::held_out(int64_t /*first*/, int64_t last) const {
  std::vector<int64_t> out;
  const int64_t data =
      static_cast<int64_t>(config_.tests_from > 0 ? config_.tests_from : config_.examples.size());
  if (config_.test_rest)
    for (int64_t n = last + 1; n <= data; ++n) out.push_back(n);
  for (int64_t n = std::max(data, last) + 1; n <= static_cast<int64_t>(config_.examples.size());
       ++n)
    out.push_back(n);
  return out;
}

nlohmann::json Examples::results(const Tape& tp) const {
  const Example& e = example(tp.instance);
  return {{"input", e.in},
          {"expected", e.out},
          {config_.on_Ds ? "Ds" : "ds", config_.on_Ds ? tp.Ds_values() : tp.ds_values()}};
}

}  // namespace oops
