#include "run/commands/bench.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/files.hpp"
#include "core/hash.hpp"
#include "domains/registry.hpp"
#include "machine/domain.hpp"
#include "run/analysis/exec.hpp"
#include "run/rundir/atomic_file.hpp"
#include "run/rundir/text.hpp"
#include "search/search.hpp"

namespace oops {

namespace fs = std::filesystem;

const char* const kHanoiP5 =
    "defnp 2toD grt c2 c2 endnp boostq delD delD bsf 2toD fromD delD delD delD fromD bsf by2 bsf "
    "by2 fromD delD delD fromD cpnb bsf";
const char* const kSymmetrySolver = "defnp c1 calltp c2 endnp";
const char* const kHanoiSolver = "c3 dec boostq defnp c4 calltp c3 c5 calltp endnp";

PreparedProgram::PreparedProgram(const std::string& experiment,
                                 const std::vector<std::string>& programs, int64_t n)
    : x(load_experiment(experiment)), setup(setup_programs(x, programs)) {
  const size_t family = x.families.size() - 1;
  domain = x.families[family].domain;
  tape = std::make_unique<Tape>(task_tape(x, setup, family, n));
}

RunResult PreparedProgram::run_once(UndoLog& log, Time limit, bool stepwise, Time& t,
                                    uint64_t& steps) {
  t = 0;
  steps = 0;
  RunResult r;
  do {
    r = run(setup.m, setup.qp, *tape, log, t, limit, stepwise ? 1 : INT64_MAX, steps);
  } while (r.stop == Stop::STEPS);
  return r;
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A published program run `runs` times on one instance, each run undone through the log.
BenchResult program_workload(const std::string& experiment,
                             const std::vector<std::string>& programs, int64_t n, int runs) {
  PreparedProgram p(experiment, programs, n);
  UndoLog log;
  const uint64_t initial = p.tape->hash();
  BenchResult b;
  Time t = 0;
  uint64_t steps = 0;
  RunResult r{};
  nlohmann::json results;
  uint64_t final_hash = 0;
  double untimed = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < runs; ++k) {
    log.next_epoch();  // a fresh epoch, so that every cell written is saved again
    const size_t mark = log.mark();
    r = p.run_once(log, 100000000000, false, t, steps);
    if (k == 0) {
      // the outcome of the first run, outside the timing
      const auto u0 = std::chrono::steady_clock::now();
      results = p.domain->results(*p.tape);
      final_hash = p.tape->hash();
      untimed = seconds_since(u0);
    }
    log.undo_to(mark);
    if (k > 0 && (t != b.stats.time_units / k || steps != b.stats.instructions / k))
      throw Error("bench: run " + std::to_string(k + 1) +
                  " of the same program took other time units");
    b.stats.time_units += t;
    b.stats.instructions += steps;
  }
  b.wall_s = seconds_since(t0) - untimed;
  if (p.tape->hash() != initial) throw Error("bench: the undo log did not restore the tape");
  b.counters = {{"runs", runs},
                {"outcome", stop_name(r.stop)},
                {"run_time_units", t},
                {"run_instructions", steps},
                {"results", results},
                {"tape_hash", hex64(final_hash)},
                {"time_units", b.stats.time_units},
                {"instructions", b.stats.instructions}};
  return b;
}

// The first `tasks` tasks of an experiment, searched as `oops run` does.
BenchResult search_workload(const std::string& experiment, size_t tasks, int threads) {
  const Experiment x = load_experiment(experiment);
  Searcher s(x);
  s.set_parallelism({.threads = threads});
  BenchResult b;
  nlohmann::json list = nlohmann::json::array();
  const auto t0 = std::chrono::steady_clock::now();
  while (list.size() < tasks && !s.finished()) {
    const TaskResult r = s.solve_next();
    nlohmann::json task = {{"index", r.index},
                           {"name", r.name},
                           {"solved", r.solved},
                           {"T", r.T},
                           {"search", r.search},
                           {"start", r.start},
                           {"program", s.model().lang.format(r.program)},
                           {"results", r.results}};
    put_fields(task, r.stats);
    list.push_back(task);
  }
  b.wall_s = seconds_since(t0);
  b.stats = s.stats();
  b.counters = {{"tasks", list}, {"a_frozen", s.model().a_frozen}, {"a_last", s.model().a_last}};
  put_fields(b.counters, b.stats);
  nlohmann::json stats = nlohmann::json::object();
  for (const TaskFamily& f : x.families) {
    const nlohmann::json st_f = f.domain->statistics();
    if (st_f.is_object()) stats.update(st_f);
  }
  if (!stats.empty()) b.statistics = stats;
  return b;
}

// The fresh half of phase T = 2^phase of Hanoi n = 3 as `oops run hanoi` meets it: Try on the
// ring of Hanoi n = 1..3 after the 1^n2^n programs and the Hanoi n <= 2 program are frozen (as the
// run froze them). The search's hot path: every prefix runs on three tapes in turn.
BenchResult hanoi_ring_workload(int phase, int threads) {
  const Experiment x = load_experiment("hanoi");
  Searcher s(x);
  s.set_parallelism({.threads = threads});
  const size_t family = x.family_of("hanoi");
  SearchState st = state_after(x, {"defnp 2toD grt c2 c2 endnp delD endnp 2toD", kSymmetrySolver,
                                   "mvdsk c3 boostq dec c3 dec c3 mvdsk c3 mvdsk c3 mvdsk"});
  std::vector<size_t> ring;
  for (size_t k = 0; k < st.tasks.size() && ring.size() < 3; ++k)
    if (st.tasks[k].family == family) ring.push_back(k);
  st.next = ring.back();
  s.restore(st);
  s.set_T(Time{1} << phase);
  BenchResult b;
  const auto t0 = std::chrono::steady_clock::now();
  const Addr root = st.frozen.a_frozen();
  const bool solved = s.search_phase(root, root + 1, ring, ring.size() - 1, 0.5);
  b.wall_s = seconds_since(t0);
  b.stats = s.stats();
  b.counters = {{"phase", phase}, {"solved", solved}};
  put_fields(b.counters, b.stats);
  return b;
}

}  // namespace

const std::vector<BenchWorkload>& bench_workloads() {
  static const std::vector<BenchWorkload> w = {
      {"hanoi-solver-20", "the published Hanoi solver on 20 disks (2^20 - 1 moves)"},
      {"symmetry-solver-30", "the published 1^n2^n solver on n = 30, run 20000 times"},
      {"symmetry-tasks", "the search for tasks 1..5 of experiments/symmetry.toml"},
      {"snake-task-1", "the search for task 1 of experiments/snake.toml (2 m)"},
      {"hanoi-ring-34", "the fresh half of phase 2^34 of Hanoi n = 3 (a ring of three tapes)"},
  };
  return w;
}

BenchResult run_bench_workload(const std::string& name, int threads) {
  BenchResult b;
  if (name == "hanoi-solver-20")
    b = program_workload("hanoi", {kHanoiP5, kSymmetrySolver, kHanoiSolver}, 20, 1);
  else if (name == "symmetry-solver-30")
    b = program_workload("symmetry", {kSymmetrySolver}, 30, 20000);
  else if (name == "symmetry-tasks")
    b = search_workload("symmetry", 5, threads);
  else if (name == "snake-task-1")
    b = search_workload("snake", 1, threads);
  else if (name == "hanoi-ring-34")
    b = hanoi_ring_workload(34, threads);
  else
    throw Error("bench: no workload '" + name + "'");
  b.name = name;
  b.signature = hex64(fnv1a(b.counters.dump()));
  return b;
}

std::string default_signatures_file() {
  const fs::path here = fs::path("bench") / "signatures.json";
  if (fs::is_regular_file(here)) return here.string();
  return (fs::path(OOPS_SOURCE_DIR) / "bench" / "signatures.json").string();
}

nlohmann::json load_signatures(const std::string& path) {
  std::string text;
  if (!read_file_capped(path, kMaxRunFileBytes, &text))
    throw Error(path + ": cannot read the recorded signatures");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw Error(path + ": malformed (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("workloads") || !j["workloads"].is_object())
    throw Error(path + ": no \"workloads\" object");
  return j;
}

namespace {

std::string count(uint64_t v) { return v ? std::to_string(v) : "-"; }

// The counters that differ between two counter objects (top-level keys), for a failed check.
std::string differences(const nlohmann::json& want, const nlohmann::json& got) {
  std::string out;
  for (const auto& [k, v] : want.items())
    if (!got.contains(k) || got[k] != v) {
      const std::string g = got.contains(k) ? got[k].dump() : "(none)";
      out += "    " + k + ": recorded " +
             (v.dump().size() > 60 ? v.dump().substr(0, 60) + "..." : v.dump()) + ", now " +
             (g.size() > 60 ? g.substr(0, 60) + "..." : g) + "\n";
    }
  for (const auto& [k, v] : got.items())
    if (!want.contains(k)) out += "    " + k + ": not recorded\n";
  return out;
}

}  // namespace

int run_bench(const BenchOptions& opt, std::FILE* out) {
  std::vector<std::string> names;
  for (const BenchWorkload& w : bench_workloads()) {
    bool chosen = opt.filter.empty();
    for (const std::string& f : opt.filter) chosen = chosen || w.name.find(f) != std::string::npos;
    if (chosen) names.push_back(w.name);
  }
  if (names.empty()) {
    std::string all;
    for (const BenchWorkload& w : bench_workloads()) all += " " + w.name;
    throw Error("bench: the filter selects no workload (workloads:" + all + ")");
  }
  const std::string sig_path = opt.signatures.empty() ? default_signatures_file() : opt.signatures;
  nlohmann::json recorded;
  if (opt.check) recorded = load_signatures(sig_path)["workloads"];

  if (!opt.json) {
    std::fprintf(out, "%-20s %-16s %12s %12s %14s %14s %9s %10s%s\n", "workload", "signature",
                 "try calls", "tests", "instructions", "time units", "wall s", "units/s",
                 opt.check ? "  check" : "");
    std::fflush(out);
  }
  int status = 0;
  std::string combined, failures;
  nlohmann::json written = nlohmann::json::object();
  for (const std::string& name : names) {
    BenchResult best = run_bench_workload(name, opt.threads);
    for (int k = 1; k < opt.repeat; ++k) {
      BenchResult again = run_bench_workload(name, opt.threads);
      if (again.signature != best.signature) {
        failures += name + ": repetition " + std::to_string(k + 1) + " gave signature " +
                    again.signature + ", the first " + best.signature + " (not deterministic)\n";
        status = 1;
      }
      if (again.wall_s < best.wall_s) best = std::move(again);
    }
    combined += best.signature;
    written[name] = {{"signature", best.signature}, {"counters", best.counters}};
    std::string check;
    if (opt.check) {
      if (!recorded.contains(name)) {
        check = "MISSING";
        failures += name + ": no recorded signature in " + sig_path + "\n";
        status = 1;
      } else if (recorded[name].value("signature", "") != best.signature) {
        check = "DIFFERS";
        failures +=
            name + ": signature " + best.signature + ", recorded " +
            recorded[name].value("signature", "") + "\n" +
            differences(recorded[name].value("counters", nlohmann::json::object()), best.counters);
        status = 1;
      } else {
        check = "ok";
      }
    }
    const SearchStats& c = best.stats;
    const double rate = best.wall_s > 0 ? static_cast<double>(c.time_units) / best.wall_s : 0;
    if (opt.json) {
      nlohmann::json j = {
          {"name", name},           {"signature", best.signature}, {"time_units", c.time_units},
          {"wall_s", best.wall_s},  {"units_per_s", rate},         {"repeat", opt.repeat},
          {"threads", opt.threads}, {"counters", best.counters}};
      if (!best.statistics.is_null()) j["statistics"] = best.statistics;
      if (opt.check) j["check"] = check;
      std::fprintf(out, "%s\n", j.dump().c_str());
    } else {
      std::fprintf(out, "%-20s %-16s %12s %12s %14llu %14lld %9.3f %10s%s%s\n", name.c_str(),
                   best.signature.c_str(), count(c.try_calls).c_str(), count(c.tests).c_str(),
                   static_cast<unsigned long long>(c.instructions),
                   static_cast<long long>(c.time_units), best.wall_s, si(rate).c_str(),
                   opt.check ? "  " : "", check.c_str());
    }
    std::fflush(out);
  }
  if (!opt.json) {
    std::fprintf(out, "signature of the %zu workload%s: %s", names.size(),
                 names.size() == 1 ? "" : "s", hex64(fnv1a(combined)).c_str());
    if (opt.repeat > 1) std::fprintf(out, " (wall: best of %d)", opt.repeat);
    if (opt.threads > 1) std::fprintf(out, " (%d search threads)", opt.threads);
    std::fprintf(out, "\n");
  }
  if (!failures.empty())
    std::fprintf(stderr, "oops bench: check failed\n%s", failures.c_str());
  else if (opt.check && !opt.json)
    std::fprintf(out, "check: every signature equals the one in %s\n", sig_path.c_str());

  if (!opt.write.empty()) {
    // keep the recorded workloads that were not run
    nlohmann::json file = {{"comment",
                            "oops bench signatures: `oops bench --check` compares; regenerate with "
                            "`oops bench --write bench/signatures.json` only for a change of "
                            "behaviour, and say so in the commit message"},
                           {"workloads", nlohmann::json::object()}};
    if (fs::exists(opt.write)) file["workloads"] = load_signatures(opt.write)["workloads"];
    for (const auto& [k, v] : written.items()) file["workloads"][k] = v;
    write_file_atomic(opt.write, file.dump(2) + "\n");
  }
  return status;
}

}  // namespace oops
