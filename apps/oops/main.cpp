// The oops command line: parses and checks the arguments, and calls the command's body
// (src/run/commands.hpp) or the library.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "run/bench.hpp"
#include "run/commands.hpp"
#include "run/job_log.hpp"
#include "run/memory_budget.hpp"
#include "run/summary.hpp"
#include "run/sweep.hpp"

using namespace oops;

namespace {

// Every failure is reported as one line (a message can carry a library's newlines, e.g. MuJoCo's).
void print_error(const std::string& what) {
  std::string line;
  bool space = false;
  for (char c : what) {
    if (c == '\n' || c == '\r' || c == '\t' || c == ' ') {
      space = !line.empty();
      continue;
    }
    if (space) line += ' ';
    space = false;
    line += c;
  }
  std::fprintf(stderr, "oops: error: %s\n", line.c_str());
}

// --tasks N: a count of at least 1 (CLI11's PositiveNumber names the range in doubles)
const CLI::Validator kAtLeastOne(
    [](std::string& s) -> std::string {
      size_t used = 0;
      long long v = 0;
      try {
        v = std::stoll(s, &used);
      } catch (const std::exception&) {
      }
      if (used != s.size() || v < 1) return "must be a whole number of at least 1, not '" + s + "'";
      return {};
    },
    "N>=1");

// --max-time T: a time in units, 1..2^63-1; a larger number is an error, not a saturated limit
const CLI::Validator kTimeUnits(
    [](std::string& s) -> std::string {
      int64_t v = 0;
      const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      if (ec == std::errc::result_out_of_range)
        return "'" + s + "' is more time units than oops counts (at most 9223372036854775807)";
      if (ec != std::errc() || end != s.data() + s.size() || v < 1)
        return "must be a whole number of time units of at least 1, not '" + s + "'";
      return {};
    },
    "1..2^63-1");

// A number in [lo, hi]: CLI::Range takes "nan" (it fails no comparison) and "inf" at an open end.
CLI::Validator finite_range(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        size_t used = 0;
        double v = 0;
        try {
          v = std::stod(s, &used);
        } catch (const std::exception&) {
        }
        if (used != s.size() || !std::isfinite(v) || v < lo || v > hi)
          return "must be a number in [" + CLI::detail::to_string(lo) + ", " +
                 CLI::detail::to_string(hi) + "], not '" + s + "'";
        return {};
      },
      "[" + CLI::detail::to_string(lo) + " - " + CLI::detail::to_string(hi) + "]");
}

// a file or directory name: "" is no name (`--out ''` once meant the default silently)
const CLI::Validator kNonEmpty(
    [](std::string& s) -> std::string { return s.empty() ? "must not be empty" : std::string(); },
    "NAME");

// --memory SIZE: an amount of memory, 512M, 8G, ... (run/memory_budget.hpp)
const CLI::Validator kMemorySize(
    [](std::string& s) -> std::string {
      try {
        parse_bytes(s);
      } catch (const Error& e) {
        return e.what();
      }
      return {};
    },
    "SIZE");
constexpr const char* kMemoryHelp =
    "the most memory the tapes may take, e.g. 8G (default: this machine's memory); checked "
    "against an estimate from the experiment's [limits] before the search starts";

// `oops render`'s arguments: which of its two forms, and the ranges (here, for one-line messages)
void check_render_args(const RenderArgs& a) {
  const bool from_run = !a.dir.empty();
  if (from_run == !a.experiment.empty())
    throw Error(
        "render: give a run directory and --task (oops render DIR --task K), or --experiment and "
        "--program");
  if (from_run && (!a.program.empty() || a.instance_given || !a.domain.empty()))
    throw Error("render: a run directory takes --task K, not --program, --instance or --domain");
  if (from_run && !a.task_given)
    throw Error("render: " + a.dir + ": which task? give --task K (1 = the first)");
  if (!from_run && (a.program.empty() || a.task_given))
    throw Error("render: --experiment needs --program (and takes no --task)");
  if (!from_run && a.opt.png.empty() && a.opt.video.empty())
    throw Error("render: --experiment needs --out FILE.png or --video FILE (where to write)");
  // ranges checked here, for one-line messages
  auto range = [](const char* what, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))
      throw Error(std::string("render: ") + what + " " + CLI::detail::to_string(v) + " is not in " +
                  CLI::detail::to_string(lo) + ".." + CLI::detail::to_string(hi));
  };
  if (from_run) range("--task", static_cast<double>(a.task), 1, 1e9);
  range("--width", a.opt.width, 16, 8192);
  range("--height", a.opt.height, 16, 8192);
  range("--columns", a.opt.columns, 1, 1000);
  range("--snapshots", static_cast<double>(a.snapshots), 2, 100000);
  range("--fps", a.opt.fps, 1, 240);
  range("--speed", a.opt.speed, 0.01, 1000);
  range("--max-time", static_cast<double>(a.max_time), 1, 9e18);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"oops: the Optimal Ordered Problem Solver"};
  app.require_subcommand(1);

  std::string experiment, domain, program;
  int64_t instance = 0;  // 0: not given
  Time max_time = 100000000000;
  bool trace = false, json = false;
  std::string memory;  // --memory: empty = this machine's
  CLI::App* exec = app.add_subcommand("exec", "run a program on one task instance");
  exec->add_option("--experiment,-e", experiment, "experiment name or TOML file")->required();
  exec->add_option("--instance,-n", instance,
                   "the task's instance (n of 1^n2^n, number of Hanoi disks, an examples "
                   "problem's number, ...; default: the domain's choice, usually the family's "
                   "first instance); a task of several examples runs on each, then on those held "
                   "out")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 40));
  exec->add_option("--domain", domain, "which task family of the experiment (default: its last)");
  exec->add_option("--max-time", max_time, "time limit in units")
      ->check(kTimeUnits)
      ->capture_default_str();
  exec->add_flag("--trace", trace, "print every executed instruction like the paper's Table 1");
  exec->add_flag("--json", json, "print the outcome as one JSON object");
  exec->add_option("--memory", memory, kMemoryHelp)->check(kMemorySize);
  exec->add_option("program", program, "program text; 'p1 | p2 | p3' freezes p1, p2 and runs p3")
      ->required();

  CLI::App* instr = app.add_subcommand("instructions", "list an experiment's opcode table");
  instr->add_option("experiment", experiment, "experiment name or TOML file")->required();
  instr->add_option("--domain", domain, "whose initial probabilities to show");

  std::string out_dir, run_dir;
  size_t max_tasks = 0;
  int threads = 1;
  bool lsearch = false, quiet = false;
  CLI::App* runc = app.add_subcommand("run", "run an experiment's task sequence (OOPS search)");
  runc->add_option("experiment", experiment, "experiment name (experiments/NAME.toml) or TOML file")
      ->required();
  runc->add_option("--out", out_dir, "run directory (default: a new directory under runs/)")
      ->check(kNonEmpty);
  runc->add_option("--tasks", max_tasks, "stop after N tasks")->check(kAtLeastOne);
  runc->add_flag("--lsearch", lsearch, "non-incremental LSEARCH baseline: no reuse of solutions");
  runc->add_flag("--quiet,-q", quiet, "no per-task lines");
  runc->add_option("--threads,-j", threads, "search threads (the results do not depend on it)")
      ->check(CLI::Range(1, 256));
  runc->add_option("--memory", memory, kMemoryHelp)->check(kMemorySize);
  double split_fraction = 0, split_budget = 0;
  const char* kSplitFractionHelp =
      "subtrees below this fraction of a phase's probability become jobs for threads and MPI "
      "ranks (default 1/4096; the results do not depend on it; docs/cluster.md, Scaling)";
  const char* kSplitBudgetHelp =
      "phases with a budget P*T below this many units run unsplit (default 2^20; the results do "
      "not depend on it)";
  runc->add_option("--split-fraction", split_fraction, kSplitFractionHelp)
      ->check(finite_range(1e-12, 1.0));
  runc->add_option("--split-budget", split_budget, kSplitBudgetHelp)
      ->check(finite_range(0.0, 1e30));
  std::string job_log;
  const char* kJobLogHelp =
      "append what each split phase's jobs cost to this file, one JSON line a half phase (for "
      "oops scaling; docs/cluster.md)";
  runc->add_option("--job-log", job_log, kJobLogHelp)->check(kNonEmpty);
  int simulate_workers = 0;
  const char* kSimulateHelp =
      "search each split phase as on N workers, one at a time in virtual time, and write how long "
      "each half would take to the job log (needs --job-log; docs/cluster.md, Simulated with "
      "parts)";
  runc->add_option("--simulate-workers", simulate_workers, kSimulateHelp)
      ->check(CLI::Range(1, 4096));

  CLI::App* resume =
      app.add_subcommand("resume", "continue a stopped or killed run from its checkpoint");
  resume->add_option("dir", run_dir, "run directory")->required();
  resume->add_option("--tasks", max_tasks, "stop once N tasks are done in all")->check(kAtLeastOne);
  resume->add_flag("--quiet,-q", quiet, "no per-task lines");
  resume->add_option("--threads,-j", threads, "search threads (the results do not depend on it)")
      ->check(CLI::Range(1, 256));
  resume->add_option("--memory", memory, kMemoryHelp)->check(kMemorySize);
  resume->add_option("--split-fraction", split_fraction, kSplitFractionHelp)
      ->check(finite_range(1e-12, 1.0));
  resume->add_option("--split-budget", split_budget, kSplitBudgetHelp)
      ->check(finite_range(0.0, 1e30));
  resume->add_option("--job-log", job_log, kJobLogHelp)->check(kNonEmpty);
  resume->add_option("--simulate-workers", simulate_workers, kSimulateHelp)
      ->check(CLI::Range(1, 4096));

  std::string scaling_log;
  ScalingOptions scaling_opt;
  double latency_us = scaling_opt.latency_s * 1e6;
  CLI::App* scaling = app.add_subcommand(
      "scaling", "replay a job log's phases on simulated MPI ranks: speed-up and load balance");
  scaling->add_option("log", scaling_log, "a job log (oops run --job-log FILE)")->required();
  scaling->add_option("--ranks", scaling_opt.ranks, "the numbers of ranks to simulate")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  scaling->add_option("--threads,-j", scaling_opt.threads, "worker threads a rank [1]")
      ->check(CLI::Range(1, 256));
  scaling->add_flag("--wall", scaling_opt.wall,
                    "replay the jobs' wall seconds instead of their time units");
  scaling->add_option("--latency-us", latency_us, "one message, in microseconds [20]")
      ->check(CLI::Range(0.0, 1e9));
  scaling->add_option("--min-phase", scaling_opt.min_log2_T, "only phases with T >= 2^N")
      ->check(CLI::Range(0, 62));

  CLI::App* show = app.add_subcommand("show", "print a run directory's summary as a table");
  show->add_option("dir", run_dir, "run directory")->required();

  CLI::App* plot = app.add_subcommand(
      "plot", "draw a run directory's per-task charts as DIR/plots/*.png (gnuplot)");
  plot->add_option("dir", run_dir, "run directory")->required();

  std::string report_out;
  CLI::App* report =
      app.add_subcommand("report", "write a run directory's report: one self-contained HTML page");
  report->add_option("dir", run_dir, "run directory")->required();
  report->add_option("--out", report_out, "the HTML file (default: DIR/report.html)")
      ->check(kNonEmpty);

  RenderArgs ra;
  CLI::App* rend =
      app.add_subcommand("render", "pictures of the snake's gait: a filmstrip PNG, and a video");
  rend->add_option("dir", ra.dir, "run directory (with --task)");
  CLI::Option* rend_task =
      rend->add_option("--task,-k", ra.task, "which task of the run to replay (1 = the first)");
  rend->add_option("--experiment,-e", ra.experiment,
                   "instead of a run: experiment name or TOML file (with --program)");
  rend->add_option("--program,-p", ra.program,
                   "program text; 'p1 | p2 | p3' freezes p1, p2 and runs p3 (as oops exec)");
  CLI::Option* rend_instance = rend->add_option(
      "--instance,-n", ra.instance, "walk required in mm (default: the experiment's stop_m)");
  rend->add_option("--domain", ra.domain,
                   "which task family of the experiment (default: its last)");
  rend->add_option("--max-time", ra.max_time, "time limit in units for --program [100000]")
      ->check(kTimeUnits);
  rend->add_option("--out,-o", ra.opt.png,
                   "the filmstrip PNG (default for a run: DIR/render/task-K.png)")
      ->check(kNonEmpty);
  rend->add_option("--video", ra.opt.video,
                   "also a video of the whole motion: FILE.mp4 or FILE.gif (needs ffmpeg)")
      ->check(kNonEmpty);
  rend->add_option("--width", ra.opt.width, "width of one picture in pixels, 16..8192 [480]");
  rend->add_option("--height", ra.opt.height, "height of one picture in pixels, 16..8192 [320]");
  rend->add_option("--columns", ra.opt.columns, "snapshots a row in the filmstrip [5]");
  rend->add_option("--snapshots", ra.snapshots,
                   "most snapshots in the filmstrip; beyond, the last one replaces the rest [40]");
  rend->add_option("--fps", ra.opt.fps, "video frames a second, 1..240 [25]");
  rend->add_option("--speed", ra.opt.speed, "simulated seconds a second of video [1]");

  BenchOptions bench_opt;
  CLI::App* bench = app.add_subcommand(
      "bench",
      "run the fixed benchmark workloads: a deterministic signature and the speed of each");
  bench->add_flag("--json", bench_opt.json, "one JSON object per workload and line");
  bench->add_option("--filter", bench_opt.filter,
                    "only the workloads whose names contain this (repeatable)");
  bench
      ->add_option("--repeat", bench_opt.repeat,
                   "run each workload N times; the best wall time counts")
      ->check(CLI::Range(1, 1000));
  bench
      ->add_option("--threads,-j", bench_opt.threads,
                   "search threads (the signatures do not depend on it)")
      ->check(CLI::Range(1, 256));
  bench->add_flag("--check", bench_opt.check,
                  "compare the signatures with the recorded ones (exit 1 if any differs)");
  bench->add_option("--signatures", bench_opt.signatures,
                    "the recorded signatures (default: bench/signatures.json)");
  bench->add_option("--write", bench_opt.write,
                    "record the signatures of the workloads run in this file");

  SweepOptions sweep_opt;
  std::vector<std::string> sweep_axes;
  CLI::App* sweep = app.add_subcommand(
      "sweep", "search a grid of variants of an experiment and tabulate how each solved its tasks");
  sweep->add_option("experiment", sweep_opt.experiment, "experiment name or TOML file")->required();
  sweep->add_option(
      "--axis,-a", sweep_axes,
      "KEY=V1;V2;...: the experiment key (a dotted path, e.g. semantics.operands, tasks.1.boost, "
      "language.instructions) and its values (repeatable; every combination is a variant)");
  sweep->add_option("--tasks", sweep_opt.tasks, "search the first N tasks of each variant")
      ->check(kAtLeastOne);
  sweep->add_option("--max-phase", sweep_opt.max_phase, "give a task up once T would pass 2^N")
      ->check(CLI::Range(1, 62));
  sweep
      ->add_option("--threads,-j", sweep_opt.threads,
                   "search threads (the results do not depend on it)")
      ->check(CLI::Range(1, 256));
  sweep->add_flag("--json", sweep_opt.json,
                  "one JSON object per variant and line instead of the table");

  // a mistyped command: say so, not "a subcommand is required"
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
      known = known || sub->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      print_error(std::string("unknown command '") + argv[1] + "' (the commands: " + names + ")");
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string help = "oops --help";
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
      if (sub->parsed()) help = "oops " + sub->get_name() + " --help";
    print_error(std::string(e.what()) + " (see " + help + ")");
    return 2;
  }

  try {
    const uint64_t memory_budget = memory.empty() ? 0 : parse_bytes(memory);
    if (*exec)
      return cmd_exec(experiment, instance, domain, program, max_time, trace, json, memory_budget);
    if (*instr) return cmd_instructions(experiment, domain);
    if (*runc || *resume) {
      RunOptions opt;
      if (*runc) opt.out_dir = out_dir;
      opt.max_tasks = max_tasks;
      opt.progress = isatty(2);
      opt.quiet = quiet;
      opt.catch_signals = true;
      opt.threads = threads;
      opt.memory_budget = memory_budget;
      opt.split_fraction = split_fraction;
      opt.split_budget = split_budget;
      opt.job_log = job_log;
      opt.simulate_workers = simulate_workers;
      if (simulate_workers > 0 && job_log.empty())
        throw Error("--simulate-workers writes what it finds to the job log: give --job-log FILE");
      return *runc ? cmd_run(experiment, lsearch, opt) : cmd_resume(run_dir, opt);
    }
    if (*rend) {
      ra.task_given = rend_task->count() > 0;
      ra.instance_given = rend_instance->count() > 0;
      check_render_args(ra);
      return cmd_render(ra);
    }
    if (*bench) return run_bench(bench_opt, stdout);
    if (*scaling) {
      scaling_opt.latency_s = latency_us * 1e-6;
      return cmd_scaling(scaling_log, scaling_opt, stdout);
    }
    if (*sweep) {
      for (const std::string& a : sweep_axes) sweep_opt.axes.push_back(parse_axis(a));
      run_sweep(sweep_opt, stdout);
      return 0;
    }
    if (*show) {
      show_run(run_dir, stdout);
      return 0;
    }
    if (*plot) return cmd_plot(run_dir);
    if (*report) return cmd_report(run_dir, report_out);
  } catch (const Error& e) {
    print_error(e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    // a run names its directory and task itself (run.cpp); anything else lands here
    print_error(
        "out of memory: the experiment's [limits] or --threads need more than this machine "
        "gave (docs/reliability.md, \"Bounds\")");
    return 2;
  } catch (const std::exception& e) {
    // not expected (a file system or JSON failure the code did not foresee): still one line
    print_error(e.what());
    return 2;
  }
  return 0;
}
