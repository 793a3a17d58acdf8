// The examples domain (docs/domains.md, "The examples domain"): task k is problem k, a tape per
// training example; a tape's inputs are on the chosen stack when the program starts, and the goal
// test compares the stack's top with the expected outputs, costing one unit per entry it reads
// (at least 1), like 1^n2^n's.
#include "domains/examples/examples.hpp"

#include <algorithm>
#include <filesystem>
#include <map>

#include "core/files.hpp"
#include "core/safe_text.hpp"
#include "machine/exec.hpp"
#include "machine/interpreter_loop.hpp"
#include "machine/options.hpp"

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

int64_t count_option(const nlohmann::json& v, const std::string& key, int64_t least) {
  if (!v.is_number_integer() || v.get<int64_t>() < least)
    throw Error("examples option '" + key + "' must be an integer >= " + std::to_string(least));
  return v.get<int64_t>();
}

// a sequence's offset: the index n of its first term (OEIS's offsets are small)
int64_t offset_option(const nlohmann::json& v, const std::string& key) {
  constexpr int64_t kLimit = int64_t{1} << 40;
  if (!v.is_number_integer() || v.get<int64_t>() < -kLimit || v.get<int64_t>() > kLimit)
    throw Error("examples option '" + key + "' must be an integer");
  return v.get<int64_t>();
}

std::string string_option(const nlohmann::json& v, const std::string& key) {
  if (!v.is_string()) throw Error("examples option '" + key + "' must be a string");
  return v.get<std::string>();
}

// The text of data file `name` (option `key`), read from the experiment's folder and kept in
// `files` as read.
std::string data_text(const std::string& key, const std::string& name,
                      const std::string& experiment_dir, std::vector<DataFile>* files) {
  const fs::path rel(name);
  bool below = !rel.empty() && rel.is_relative();
  for (const fs::path& part : rel) below = below && part != "..";
  if (!below)
    throw Error("examples option '" + key + "' = '" + printable_excerpt(name) +
                "' must be a relative path inside the experiment's folder (a run directory "
                "keeps a copy there)");
  const std::string path = (fs::path(experiment_dir) / rel).string();
  std::string text;
  refuse_links_below(experiment_dir, rel.string());
  if (!read_file_capped(path, kMaxExperimentFileBytes, &text, Links::REFUSE))
    throw Error(path + ": cannot read (" + std::strerror(errno) + ")");
  const std::string kept = rel.generic_string();
  if (std::none_of(files->begin(), files->end(), [&](const DataFile& f) { return f.path == kept; }))
    files->push_back({kept, text});
  return text;
}

// A data file's kind by its ending.
enum class FileKind { JSONL, CSV, BFILE, PSB1 };

FileKind file_kind(const std::string& key, const std::string& name) {
  const auto ends = [&](const std::string& e) {
    return name.size() > e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0;
  };
  if (ends(".jsonl")) return FileKind::JSONL;
  if (ends(".csv")) return FileKind::CSV;
  if (ends(".txt")) return FileKind::BFILE;
  if (ends(".json") || ends(".json.gz")) return FileKind::PSB1;
  throw Error("examples option '" + key + "' = '" + printable_excerpt(name) +
              "' must end in .jsonl, .csv, .txt (an OEIS b-file) or .json / .json.gz (PSB1)");
}

// The text of data file `name`, decompressed if it ends in .gz.
std::string file_text(const std::string& key, const std::string& name,
                      const std::string& experiment_dir, std::vector<DataFile>* files) {
  const std::string text = data_text(key, name, experiment_dir, files);
  const bool gz = name.size() > 3 && name.compare(name.size() - 3, 3, ".gz") == 0;
  return gz ? gunzip(text, (fs::path(experiment_dir) / name).string(), kMaxExperimentFileBytes)
            : text;
}

// The examples of option `key` (file or test_file) by the file's ending (not PSB1's: those of a
// problem are read together, ProblemOptions::psb).
std::vector<Example> examples_from_file(const std::string& key, const std::string& name,
                                        const std::string& experiment_dir,
                                        std::vector<DataFile>* files) {
  const FileKind kind = file_kind(key, name);
  const std::string text = file_text(key, name, experiment_dir, files);
  const std::string path = (fs::path(experiment_dir) / name).string();
  return kind == FileKind::JSONL ? examples_from_jsonl(text, path)
         : kind == FileKind::CSV ? examples_from_csv(text, path)
                                 : examples_from_bfile(text, path);
}

// How a problem's examples divide into those it learns from and those held out (docs/domains.md,
// "Training and test examples").
struct Split {
  int64_t train = 0;  // the first `train` examples (0: all, unless a test split asks for some)
  enum class Test { UNSET, GIVEN, COUNT, REST } test = Test::UNSET;
  int64_t test_count = 0;      // Test::COUNT: at most this many after the training ones
  std::vector<Example> given;  // Test::GIVEN: test = [...] or test_file
};

// One problem as options give it: its examples and their split.
struct ProblemOptions {
  std::string name;
  std::vector<Example> examples;
  bool has_examples = false;
  Split split;
  // PSB1 files, read together once the problem's keys are read (their string classes are
  // shared): file's, then test_file's
  std::vector<PsbFile> psb;
  bool psb_examples = false, psb_tests = false;
};

// The problem's PSB1 files, read together into its examples and given tests.
void read_psb1(ProblemOptions& p) {
  if (p.psb.empty()) return;
  std::vector<std::vector<Example>> read = examples_from_psb1(p.psb);
  size_t k = 0;
  if (p.psb_examples) p.examples = std::move(read[k++]);
  if (p.psb_tests) p.split.given = std::move(read[k]);
}

// Where one problem's keys are read to: the problem, and the experiment's folder and data files
// for the files its keys name.
struct ProblemReading {
  ProblemOptions& p;
  const std::string& experiment_dir;
  std::vector<DataFile>* files;
};

// examples or file: the problem's examples, given or in a file (PSB1's read with its test_file)
bool read_examples(const std::string& key, const nlohmann::json& v, ProblemReading& r) {
  ProblemOptions& p = r.p;
  if (p.has_examples) throw Error("examples: give 'examples' or 'file', not both");
  p.has_examples = true;
  if (key == "examples") {
    p.examples = examples_from_json(v);
  } else if (const std::string name = string_option(v, key);
             file_kind(key, name) == FileKind::PSB1) {
    p.psb.insert(p.psb.begin(), {file_text(key, name, r.experiment_dir, r.files),
                                 (fs::path(r.experiment_dir) / name).string()});
    p.psb_examples = true;
  } else {
    p.examples = examples_from_file(key, name, r.experiment_dir, r.files);
  }
  return true;
}

// test or test_file: the held-out examples, never searched, run on the program found
// (Domain::held_out)
bool read_test(const std::string& key, const nlohmann::json& v, ProblemReading& r) {
  ProblemOptions& p = r.p;
  if (p.split.test != Split::Test::UNSET)
    throw Error("examples: give 'test' or 'test_file', not both");
  if (key == "test_file") {
    p.split.test = Split::Test::GIVEN;
    const std::string name = string_option(v, key);
    if (file_kind(key, name) == FileKind::PSB1) {
      p.psb.push_back({file_text(key, name, r.experiment_dir, r.files),
                       (fs::path(r.experiment_dir) / name).string()});
      p.psb_tests = true;
    } else {
      p.split.given = examples_from_file(key, name, r.experiment_dir, r.files);
    }
  } else if (v == "rest") {
    p.split.test = Split::Test::REST;
  } else if (v.is_number_integer()) {
    p.split.test = Split::Test::COUNT;
    p.split.test_count = count_option(v, key, 0);
  } else if (v.is_array()) {
    p.split.test = Split::Test::GIVEN;
    p.split.given = examples_from_json(v);
  } else {
    return false;
  }
  return true;
}

// The keys of one problem, declared (machine/options.hpp): at the top of an examples table, and
// in each table of `problems` with its `name` (named).
std::vector<OptionSpec<ProblemReading>> problem_keys(bool named) {
  using C = ProblemReading;
  auto spec = [](const char* name, const char* kind, const char* doc, auto read) {
    return OptionSpec<C>{name, kind, doc,
                         [name, read](const nlohmann::json& v, C& r) { return read(name, v, r); }};
  };
  std::vector<OptionSpec<C>> keys = {
      spec("examples", "an array of { in = ..., out = ... }", "the problem's examples",
           read_examples),
      spec("file", "a string", "a file of examples (.jsonl, .csv, LODA's bNNNNNN.txt, PSB1's)",
           read_examples),
      spec("train", "an integer >= 1", "the first this many examples are searched",
           [](const std::string& key, const nlohmann::json& v, C& r) {
             r.p.split.train = count_option(v, key, 1);
             return true;
           }),
      spec("test", "\"rest\", a count, or an array of {in = ..., out = ...}",
           "the held-out examples", read_test),
      spec("test_file", "a string", "the held-out examples, in a file", read_test)};
  if (named)
    keys.push_back(
        spec("name", "a string", "the problem's name in the results",
             [](const std::string& key, const nlohmann::json& v, C& r) {
               r.p.name = string_option(v, key);
               if (r.p.name.empty() || r.p.name.size() > 64 || has_control_character(r.p.name))
                 throw Error("examples: a problem's name must be 1 to 64 printable characters");
               return true;
             }));
  return keys;
}

const OptionSchema<ProblemReading>& problem_options(bool named) {
  static const OptionSchema<ProblemReading> top("examples", problem_keys(false));
  static const OptionSchema<ProblemReading> one("examples", problem_keys(true));
  return named ? one : top;
}

// Adds problem p to c: its examples, training ones first, then those held out. `shared` is the
// split given for every problem, which p's own keys override.
void add_problem(ExamplesConfig& c, const ProblemOptions& p, const Split& shared,
                 const std::string& description) {
  Split s = p.split;
  if (s.train == 0) s.train = shared.train;
  if (s.test == Split::Test::UNSET) {
    s.test = shared.test;
    s.test_count = shared.test_count;
    s.given = shared.given;
  }
  const std::string who = p.name.empty() ? "examples: " : "examples: problem " + p.name + ": ";
  const auto count = static_cast<int64_t>(p.examples.size());
  if ((s.test == Split::Test::COUNT || s.test == Split::Test::REST) && s.train == 0)
    throw Error(who +
                "a test split ('test' = \"rest\" or a count) needs 'train = K', the "
                "number of examples to learn from");
  if (s.train > count)
    throw Error(who + std::to_string(count) + " examples; 'train' = " + std::to_string(s.train) +
                " needs at least that many");
  const int64_t train = s.train > 0 ? s.train : count;
  int64_t tests = 0;  // the examples after the training ones that are held out
  if (s.test == Split::Test::REST || (s.test == Split::Test::UNSET && s.train > 0))
    tests = count - train;
  else if (s.test == Split::Test::COUNT)
    tests = std::min(s.test_count, count - train);
  Problem q;
  q.name = p.name;
  q.description = description;
  q.train_first = c.examples.size();
  q.train_count = static_cast<size_t>(train);
  c.examples.insert(c.examples.end(), p.examples.begin(), p.examples.begin() + train + tests);
  q.test_first = q.train_first + q.train_count;
  q.test_count = static_cast<size_t>(tests);
  if (s.test == Split::Test::GIVEN) {
    // the given ones replace the split's (which then has none): they follow the training ones
    c.examples.resize(q.test_first);
    c.examples.insert(c.examples.end(), s.given.begin(), s.given.end());
    q.test_count = s.given.size();
  }
  c.problems.push_back(std::move(q));
}

// The problems of an OEIS stripped file, those named by `sequences` (in their order) or all.
void add_sequences(ExamplesConfig& c, const std::vector<Sequence>& all,
                   const std::map<std::string, std::string>& names,
                   const std::vector<std::string>& wanted, int64_t offset,
                   const std::map<std::string, int64_t>& offsets, const Split& split,
                   const std::string& file) {
  std::map<std::string, const Sequence*> by_anumber;
  for (const Sequence& q : all) by_anumber.emplace(q.anumber, &q);
  std::vector<const Sequence*> chosen;
  if (wanted.empty()) {
    for (const Sequence& q : all) chosen.push_back(&q);
  } else {
    for (const std::string& a : wanted) {
      const auto it = by_anumber.find(a);
      if (it == by_anumber.end())
        throw Error("examples option 'sequences': " + printable_excerpt(a) + " is not in " + file);
      chosen.push_back(it->second);
    }
  }
  if (chosen.empty()) throw Error(file + ": no sequences");
  for (const Sequence* q : chosen) {
    ProblemOptions p;
    p.name = q->anumber;
    const auto own = offsets.find(q->anumber);
    const int64_t first = own == offsets.end() ? offset : own->second;
    for (size_t k = 0; k < q->terms.size(); ++k)
      p.examples.push_back({{first + static_cast<Value>(k)}, {q->terms[k]}});
    const auto name = names.find(q->anumber);
    add_problem(c, p, split, name == names.end() ? std::string() : name->second);
  }
}

// The keys of an examples table beside a problem's (problem_options), declared
// (machine/options.hpp).
struct TopOptions {
  ExamplesConfig* c = nullptr;
  nlohmann::json problems;
  std::string problems_file, names_file;
  std::vector<std::string> sequences;
  int64_t offset = 0;
  std::map<std::string, int64_t> offsets;
  bool offset_given = false;
};

const OptionSchema<TopOptions>& top_options() {
  using C = TopOptions;
  static const OptionSchema<C> schema(
      "examples",
      {{"problems", "an array of tables, one per problem",
        "several problems, each its own task: a table of the keys above and a name",
        [](const nlohmann::json& v, C& t) {
          if (!v.is_array() || v.empty()) return false;
          t.problems = v;
          return true;
        }},
       text_option<C>(
           "problems_file", [](C & t) -> auto& { return t.problems_file; },
           "a file of integer sequences, one problem each (OEIS's stripped format)"),
       text_option<C>(
           "names_file", [](C & t) -> auto& { return t.names_file; },
           "the sequences' names (OEIS's names format)"),
       {"sequences", "an array of A-numbers", "which sequences of problems_file (all: every one)",
        [](const nlohmann::json& v, C& t) {
          if (!v.is_array()) return false;
          for (const nlohmann::json& a : v) t.sequences.push_back(string_option(a, "sequences"));
          return true;
        }},
       {"offset", "an integer", "the index of every sequence's first term",
        [](const nlohmann::json& v, C& t) {
          t.offset = offset_option(v, "offset");
          return t.offset_given = true;
        },
        [](C t) { return std::to_string(t.offset); }},
       {"offsets", "a table of A-number = offset", "the sequences' own offsets",
        [](const nlohmann::json& v, C& t) {
          if (!v.is_object()) return false;
          for (const auto& [a, o] : v.items()) t.offsets[a] = offset_option(o, "offsets." + a);
          return t.offset_given = true;
        }},
       choice_option<C, bool>(
           "stack", {{"ds", false}, {"Ds", true}}, [](C & t) -> auto& { return t.c->on_Ds; },
           "where the inputs and the output are"),
       flag_option<C>(
           "exact_stack", [](C & t) -> auto& { return t.c->exact_stack; },
           "the output must be all that is on the stack"),
       choice_option<C, GoalTiming>(
           "goal_at",
           {{"end", GoalTiming::AT_END},
            {"every_instruction", GoalTiming::AFTER_EVERY_INSTRUCTION}},
           [](C & t) -> auto& { return t.c->goal_timing; },
           "where the goal is tested: where the program ends, or after every instruction")});
  return schema;
}

}  // namespace

Examples::Examples(ExamplesConfig config)
    : Domain(config.on_Ds ? run_loop<ExamplesGoal<true>> : run_loop<ExamplesGoal<false>>),
      config_(std::move(config)) {
  problems_ = config_.problems;
  if (problems_.empty() && !config_.examples.empty()) {
    Problem every;
    every.train_count = config_.examples.size();
    every.test_first = every.train_count;
    problems_.push_back(every);
  }
}

const Examples& Examples::instance() {
  static const Examples e;
  return e;
}

std::vector<OptionInfo> Examples::options() const {
  // the keys of one problem as the top of the table takes them (`name` goes in `problems` only)
  std::vector<OptionInfo> all = problem_options(false).describe(nullptr);
  ExamplesConfig defaults;
  TopOptions top;
  top.c = &defaults;
  for (OptionInfo& o : top_options().describe(&top)) all.push_back(std::move(o));
  return all;
}

std::shared_ptr<const Domain> Examples::configure(const nlohmann::json& options,
                                                  const std::string& experiment_dir) const {
  if (options.is_null() || options.empty())
    throw Error(
        "examples needs options: examples = [{ in = ..., out = ... }, ...], file = "
        "\"NAME.jsonl\", \"NAME.csv\" or \"bNNNNNN.txt\", problems = [...] or problems_file");
  if (!options.is_object()) throw Error("examples options must be a table");
  ExamplesConfig c;
  ProblemOptions one;  // the keys of a single problem, which also give every problem's split
  TopOptions top;
  top.c = &c;
  for (const auto& [key, v] : options.items()) {
    ProblemReading reading{one, experiment_dir, &c.files};
    if (problem_options(false).read_one(key, v, reading)) continue;
    if (!top_options().read_one(key, v, top))
      throw top_options().unknown(key, "examples, file, train, test, test_file");
  }
  const nlohmann::json& problems = top.problems;
  const std::string &problems_file = top.problems_file, &names_file = top.names_file;
  const std::vector<std::string>& sequences = top.sequences;
  const int64_t offset = top.offset;
  const std::map<std::string, int64_t>& offsets = top.offsets;  // the sequences' own
  const bool offset_given = top.offset_given;
  const int sources = one.has_examples + !problems.is_null() + !problems_file.empty();
  if (sources == 0) throw Error("examples: give 'examples', 'file', 'problems' or 'problems_file'");
  if (sources > 1)
    throw Error(
        "examples: give one of 'examples' or 'file' (one problem), 'problems' or "
        "'problems_file'");
  if (problems_file.empty() && (!names_file.empty() || !sequences.empty() || offset_given))
    throw Error(
        "examples: 'names_file', 'sequences', 'offset' and 'offsets' go with 'problems_file'");
  read_psb1(one);
  if (one.has_examples) {
    add_problem(c, one, {}, "");
  } else if (!problems.is_null()) {
    if (one.split.test == Split::Test::GIVEN)
      throw Error("examples: test examples beside 'problems' belong in each problem's table");
    for (size_t k = 0; k < problems.size(); ++k) {
      try {
        if (!problems[k].is_object()) throw Error("must be a table");
        ProblemOptions p;
        ProblemReading reading{p, experiment_dir, &c.files};
        problem_options(true).read(problems[k], reading);
        if (!p.has_examples) throw Error("needs 'examples' or 'file'");
        read_psb1(p);
        add_problem(c, p, one.split, "");
      } catch (const Error& e) {
        throw Error("examples: problem " + std::to_string(k + 1) + ": " + e.what());
      }
    }
  } else {
    if (one.split.test == Split::Test::GIVEN)
      throw Error(
          "examples: test examples cannot go with 'problems_file'; give 'train' and 'test' "
          "as counts");
    const std::string path = (fs::path(experiment_dir) / problems_file).string();
    const std::vector<Sequence> all = sequences_from_stripped(
        data_text("problems_file", problems_file, experiment_dir, &c.files), path);
    std::map<std::string, std::string> names;
    if (!names_file.empty())
      names = names_from_file(data_text("names_file", names_file, experiment_dir, &c.files),
                              (fs::path(experiment_dir) / names_file).string());
    for (const auto& entry : offsets) {
      const std::string& a = entry.first;  // a named variable: clang 14 captures no binding
      if (std::none_of(all.begin(), all.end(), [&](const Sequence& q) { return q.anumber == a; }))
        throw Error("examples option 'offsets': " + printable_excerpt(a) + " is not in " + path);
    }
    add_sequences(c, all, names, sequences, offset, offsets, one.split, path);
  }
  // a problem is named in messages and tables by its name: two of one name would be confused
  std::map<std::string, size_t> seen;
  for (size_t k = 0; k < c.problems.size(); ++k)
    if (!c.problems[k].name.empty() && !seen.emplace(c.problems[k].name, k).second)
      throw Error("examples: two problems are named " + c.problems[k].name);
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
  const auto count = static_cast<int64_t>(problems_.size());
  if (count == 0) throw Error("examples: no examples (give options examples or file)");
  if (n < 1 || n > count)
    throw Error("examples: instance " + std::to_string(n) + " is no problem (" +
                (count == 1
                     ? std::string("there is one, 1: all its examples make one task, or "
                                   "the first K with train = K")
                     : "there are " + std::to_string(count) + ": 1.." + std::to_string(count)) +
                ")");
}

namespace {

// the tapes of examples[first..first+count), named 1-based
std::vector<int64_t> tape_range(size_t first, size_t count) {
  std::vector<int64_t> out;
  for (size_t k = 0; k < count; ++k) out.push_back(static_cast<int64_t>(first + k + 1));
  return out;
}

}  // namespace

std::vector<int64_t> Examples::tapes(int64_t n) const {
  return tape_range(problem(n).train_first, problem(n).train_count);
}

std::vector<int64_t> Examples::held_out(int64_t n) const {
  return tape_range(problem(n).test_first, problem(n).test_count);
}

std::string Examples::instance_label(int64_t n) const {
  const Problem& p = problem(n);
  return p.name.empty() ? Domain::instance_label(n) : p.name;
}

std::string Examples::instance_description(int64_t n) const { return problem(n).description; }

void Examples::init(Tape& tp, int64_t k) const {
  const std::vector<Value>& in = example(k).in;
  const int64_t base = config_.on_Ds ? tp.Ds0() : tp.ds0();
  for (size_t j = 0; j < in.size(); ++j) tp.init_set(base + static_cast<int64_t>(j) + 1, in[j]);
  tp.init_set(config_.on_Ds ? Tape::DDP : Tape::DP, static_cast<Value>(in.size()));
}

bool Examples::solved(const Tape& tp, Time* cost) const {
  const GoalTest g = config_.on_Ds ? ExamplesGoal<true>(tp)(tp) : ExamplesGoal<false>(tp)(tp);
  *cost += g.cost;
  return g.solved;
}

nlohmann::json Examples::results(const Tape& tp) const {
  const Example& e = example(tp.instance);
  return {{"input", e.in},
          {"expected", e.out},
          {config_.on_Ds ? "Ds" : "ds", config_.on_Ds ? tp.Ds_values() : tp.ds_values()}};
}

}  // namespace oops
