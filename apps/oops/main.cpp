// The oops command line: one add_* function a command defines its arguments and what runs it
// (the command's body: src/run/commands/commands.hpp or the library); main() parses and dispatches.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>

#include "run/commands/bench.hpp"
#include "run/commands/commands.hpp"
#include "run/commands/sweep.hpp"
#include "run/rundir/job_log.hpp"
#include "run/rundir/memory_budget.hpp"
#include "run/rundir/summary.hpp"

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

// --memory SIZE: an amount of memory, 512M, 8G, ... (run/rundir/memory_budget.hpp)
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

// One command: its subcommand of the CLI, and what runs it once the arguments are parsed. Each
// add_* function below defines one command's arguments (where they live: a struct of its own,
// shared with the action) and nothing else.
struct Command {
  CLI::App* cli;
  std::function<int()> run;
};

// The options of the commands that take --memory (exec, run, resume): "" = this machine's.
uint64_t memory_of(const std::string& memory) { return memory.empty() ? 0 : parse_bytes(memory); }

Command add_exec(CLI::App& app) {
  struct Args {
    std::string experiment, domain, program, memory;
    int64_t instance = 0;  // 0: not given
    Time max_time = 100000000000;
    bool trace = false, json = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("exec", "run a program on one task instance");
  c->add_option("--experiment,-e", a->experiment, "experiment name or TOML file")->required();
  c->add_option("--instance,-n", a->instance,
                "the task's instance (n of 1^n2^n, number of Hanoi disks, an examples problem's "
                "number, ...; default: the domain's choice, usually the family's first instance); "
                "a task of several examples runs on each, then on those held out")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 40));
  c->add_option("--domain", a->domain, "which task family of the experiment (default: its last)");
  c->add_option("--max-time", a->max_time, "time limit in units")
      ->check(kTimeUnits)
      ->capture_default_str();
  c->add_flag("--trace", a->trace, "print every executed instruction like the paper's Table 1");
  c->add_flag("--json", a->json, "print the outcome as one JSON object");
  c->add_option("--memory", a->memory, kMemoryHelp)->check(kMemorySize);
  c->add_option("program", a->program, "program text; 'p1 | p2 | p3' freezes p1, p2 and runs p3")
      ->required();
  return {c, [a] {
            return cmd_exec(a->experiment, a->instance, a->domain, a->program, a->max_time,
                            a->trace, a->json, memory_of(a->memory));
          }};
}

Command add_instructions(CLI::App& app) {
  struct Args {
    std::string experiment, domain;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("instructions", "list an experiment's opcode table");
  c->add_option("experiment", a->experiment, "experiment name or TOML file")->required();
  c->add_option("--domain", a->domain, "whose initial probabilities to show");
  return {c, [a] { return cmd_instructions(a->experiment, a->domain); }};
}

Command add_options(CLI::App& app) {
  struct Args {
    std::string domain;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("options", "list the options a domain's [[tasks]] entry takes");
  c->add_option("domain", a->domain, "a domain's name (snake, robot, examples, ...)")->required();
  c->add_flag("--json", a->json, "one JSON object per option and line");
  return {c, [a] { return cmd_options(a->domain, a->json); }};
}

// What oops run and oops resume share: how the search runs, not what it searches.
struct SearchFlags {
  size_t max_tasks = 0;
  int threads = 1;
  bool quiet = false;
  std::string memory, job_log;
  double split_fraction = 0, split_budget = 0;
  CLI::Option *split_fraction_given = nullptr, *split_budget_given = nullptr;
  int simulate_workers = 0;

  void add_to(CLI::App* c, const char* tasks_help) {
    c->add_option("--tasks", max_tasks, tasks_help)->check(kAtLeastOne);
    c->add_flag("--quiet,-q", quiet, "no per-task lines");
    c->add_option("--threads,-j", threads, "search threads (the results do not depend on it)")
        ->check(CLI::Range(1, 256));
    c->add_option("--memory", memory, kMemoryHelp)->check(kMemorySize);
    split_fraction_given =
        c->add_option(
             "--split-fraction", split_fraction,
             "subtrees below this fraction of a phase's probability become jobs for threads "
             "and MPI ranks (default 1/4096; the results do not depend on it; "
             "docs/cluster.md, Scaling)")
            ->check(finite_range(1e-12, 1.0));
    split_budget_given =
        c->add_option(
             "--split-budget", split_budget,
             "phases with a budget P*T below this many units run unsplit (default 2^20; the "
             "results do not depend on it)")
            ->check(finite_range(0.0, 1e30));
    c->add_option("--job-log", job_log,
                  "append what each split phase's jobs cost to this file, one JSON line a half "
                  "phase (for oops scaling; docs/cluster.md)")
        ->check(kNonEmpty);
    c->add_option("--simulate-workers", simulate_workers,
                  "search each split phase as on N workers, one at a time in virtual time, and "
                  "write how long each half would take to the job log (needs --job-log; "
                  "docs/cluster.md, Simulated with parts)")
        ->check(CLI::Range(1, 4096));
  }

  RunOptions options() const {
    if (simulate_workers > 0 && job_log.empty())
      throw Error("--simulate-workers writes what it finds to the job log: give --job-log FILE");
    RunOptions opt;
    opt.max_tasks = max_tasks;
    opt.progress = isatty(2);
    opt.quiet = quiet;
    opt.catch_signals = true;
    opt.threads = threads;
    opt.memory_budget = memory_of(memory);
    if (split_fraction_given->count() > 0) opt.split_fraction = split_fraction;
    if (split_budget_given->count() > 0) opt.split_budget = split_budget;
    opt.job_log = job_log;
    opt.simulate_workers = simulate_workers;
    return opt;
  }
};

Command add_run(CLI::App& app) {
  struct Args {
    std::string experiment, out_dir;
    bool lsearch = false;
    SearchFlags search;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("run", "run an experiment's task sequence (OOPS search)");
  c->add_option("experiment", a->experiment, "experiment name (experiments/NAME.toml) or TOML file")
      ->required();
  c->add_option("--out", a->out_dir, "run directory (default: a new directory under runs/)")
      ->check(kNonEmpty);
  c->add_flag("--lsearch", a->lsearch, "non-incremental LSEARCH baseline: no reuse of solutions");
  a->search.add_to(c, "stop after N tasks");
  return {c, [a] {
            RunOptions opt = a->search.options();
            opt.out_dir = a->out_dir;
            return cmd_run(a->experiment, a->lsearch, opt);
          }};
}

Command add_resume(CLI::App& app) {
  struct Args {
    std::string dir;
    SearchFlags search;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c =
      app.add_subcommand("resume", "continue a stopped or killed run from its checkpoint");
  c->add_option("dir", a->dir, "run directory")->required();
  a->search.add_to(c, "stop once N tasks are done in all");
  return {c, [a] { return cmd_resume(a->dir, a->search.options()); }};
}

Command add_scaling(CLI::App& app) {
  struct Args {
    std::string log;
    ScalingOptions opt;
    double latency_us = ScalingOptions().latency_s * 1e6;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand(
      "scaling", "replay a job log's phases on simulated MPI ranks: speed-up and load balance");
  c->add_option("log", a->log, "a job log (oops run --job-log FILE)")->required();
  c->add_option("--ranks", a->opt.ranks, "the numbers of ranks to simulate")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  c->add_option("--threads,-j", a->opt.threads, "worker threads a rank [1]")
      ->check(CLI::Range(1, 256));
  c->add_flag("--wall", a->opt.wall, "replay the jobs' wall seconds instead of their time units");
  c->add_option("--latency-us", a->latency_us, "one message, in microseconds [20]")
      ->check(CLI::Range(0.0, 1e9));
  c->add_option("--min-phase", a->opt.min_log2_T, "only phases with T >= 2^N")
      ->check(CLI::Range(0, 62));
  return {c, [a] {
            a->opt.latency_s = a->latency_us * 1e-6;
            return cmd_scaling(a->log, a->opt, stdout);
          }};
}

// show, plot and report read a run directory
Command add_show(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  CLI::App* c = app.add_subcommand("show", "print a run directory's summary as a table");
  c->add_option("dir", *dir, "run directory")->required();
  return {c, [dir] {
            show_run(*dir, stdout);
            return 0;
          }};
}

Command add_plot(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  CLI::App* c = app.add_subcommand(
      "plot", "draw a run directory's per-task charts as DIR/plots/*.png (gnuplot)");
  c->add_option("dir", *dir, "run directory")->required();
  return {c, [dir] { return cmd_plot(*dir); }};
}

Command add_report(CLI::App& app) {
  struct Args {
    std::string dir, out;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c =
      app.add_subcommand("report", "write a run directory's report: one self-contained HTML page");
  c->add_option("dir", a->dir, "run directory")->required();
  c->add_option("--out", a->out, "the HTML file (default: DIR/report.html)")->check(kNonEmpty);
  return {c, [a] { return cmd_report(a->dir, a->out); }};
}

Command add_render(CLI::App& app) {
  auto ra = std::make_shared<RenderArgs>();
  CLI::App* c =
      app.add_subcommand("render", "pictures of the snake's gait: a filmstrip PNG, and a video");
  c->add_option("dir", ra->dir, "run directory (with --task)");
  CLI::Option* task =
      c->add_option("--task,-k", ra->task, "which task of the run to replay (1 = the first)");
  c->add_option("--experiment,-e", ra->experiment,
                "instead of a run: experiment name or TOML file (with --program)");
  c->add_option("--program,-p", ra->program,
                "program text; 'p1 | p2 | p3' freezes p1, p2 and runs p3 (as oops exec)");
  CLI::Option* instance = c->add_option("--instance,-n", ra->instance,
                                        "walk required in mm (default: the experiment's stop_m)");
  c->add_option("--domain", ra->domain, "which task family of the experiment (default: its last)");
  c->add_option("--max-time", ra->max_time, "time limit in units for --program [100000]")
      ->check(kTimeUnits);
  c->add_option("--out,-o", ra->opt.png,
                "the filmstrip PNG (default for a run: DIR/render/task-K.png)")
      ->check(kNonEmpty);
  c->add_option("--video", ra->opt.video,
                "also a video of the whole motion: FILE.mp4 or FILE.gif (needs ffmpeg)")
      ->check(kNonEmpty);
  c->add_option("--width", ra->opt.width, "width of one picture in pixels, 16..8192 [480]");
  c->add_option("--height", ra->opt.height, "height of one picture in pixels, 16..8192 [320]");
  c->add_option("--columns", ra->opt.columns, "snapshots a row in the filmstrip [5]");
  c->add_option("--snapshots", ra->snapshots,
                "most snapshots in the filmstrip; beyond, the last one replaces the rest [40]");
  c->add_option("--fps", ra->opt.fps, "video frames a second, 1..240 [25]");
  c->add_option("--speed", ra->opt.speed, "simulated seconds a second of video [1]");
  return {c, [ra, task, instance] {
            ra->task_given = task->count() > 0;
            ra->instance_given = instance->count() > 0;
            check_render_args(*ra);
            return cmd_render(*ra);
          }};
}

Command add_bench(CLI::App& app) {
  auto opt = std::make_shared<BenchOptions>();
  CLI::App* c = app.add_subcommand(
      "bench",
      "run the fixed benchmark workloads: a deterministic signature and the speed of each");
  c->add_flag("--json", opt->json, "one JSON object per workload and line");
  c->add_option("--filter", opt->filter,
                "only the workloads whose names contain this (repeatable)");
  c->add_option("--repeat", opt->repeat, "run each workload N times; the best wall time counts")
      ->check(CLI::Range(1, 1000));
  c->add_option("--threads,-j", opt->threads, "search threads (the signatures do not depend on it)")
      ->check(CLI::Range(1, 256));
  c->add_flag("--check", opt->check,
              "compare the signatures with the recorded ones (exit 1 if any differs)");
  c->add_option("--signatures", opt->signatures,
                "the recorded signatures (default: bench/signatures.json)");
  c->add_option("--write", opt->write, "record the signatures of the workloads run in this file");
  return {c, [opt] { return run_bench(*opt, stdout); }};
}

Command add_sweep(CLI::App& app) {
  struct Args {
    SweepOptions opt;
    std::vector<std::string> axes;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand(
      "sweep", "search a grid of variants of an experiment and tabulate how each solved its tasks");
  c->add_option("experiment", a->opt.experiment, "experiment name or TOML file")->required();
  c->add_option("--axis,-a", a->axes,
                "KEY=V1;V2;...: the experiment key (a dotted path, e.g. semantics.operands, "
                "tasks.1.boost, language.instructions) and its values (repeatable; every "
                "combination is a variant)");
  c->add_option("--tasks", a->opt.tasks, "search the first N tasks of each variant")
      ->check(kAtLeastOne);
  c->add_option("--max-phase", a->opt.max_phase, "give a task up once T would pass 2^N")
      ->check(CLI::Range(1, 62));
  c->add_option("--threads,-j", a->opt.threads, "search threads (the results do not depend on it)")
      ->check(CLI::Range(1, 256));
  c->add_flag("--json", a->opt.json, "one JSON object per variant and line instead of the table");
  return {c, [a] {
            for (const std::string& axis : a->axes) a->opt.axes.push_back(parse_axis(axis));
            run_sweep(a->opt, stdout);
            return 0;
          }};
}

// Parses the command line; the exit status if it ends here (help, or an error said in one line).
std::optional<int> parse(CLI::App& app, int argc, char** argv) {
  const std::vector<CLI::App*> subs = app.get_subcommands([](CLI::App*) { return true; });
  // a mistyped command: say so, not "a subcommand is required"
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : subs) {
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
    for (const CLI::App* sub : subs)
      if (sub->parsed()) help = "oops " + sub->get_name() + " --help";
    print_error(std::string(e.what()) + " (see " + help + ")");
    return 2;
  }
  return std::nullopt;
}

// Runs a command; every failure is one line on stderr and exit status 2.
int run_reporting_errors(const std::function<int()>& command) {
  try {
    return command();
  } catch (const Error& e) {
    print_error(e.what());
  } catch (const std::bad_alloc&) {
    // a run names its directory and task itself (run.cpp); anything else lands here
    print_error(
        "out of memory: the experiment's [limits] or --threads need more than this machine "
        "gave (docs/reliability.md, \"Bounds\")");
  } catch (const std::exception& e) {
    // not expected (a file system or JSON failure the code did not foresee): still one line
    print_error(e.what());
  }
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"oops: the Optimal Ordered Problem Solver"};
  app.require_subcommand(1);
  const std::vector<Command> commands = {add_exec(app),   add_instructions(app), add_options(app),
                                         add_run(app),    add_resume(app),       add_scaling(app),
                                         add_show(app),   add_plot(app),         add_report(app),
                                         add_render(app), add_bench(app),        add_sweep(app)};
  if (const std::optional<int> ended = parse(app, argc, argv)) return *ended;
  for (const Command& c : commands)
    if (c.cli->parsed()) return run_reporting_errors(c.run);
  return 0;
}
