// The oops command line: thin, parses flags and calls the library.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "domains/registry.hpp"
#include "run/bench.hpp"
#include "run/exec.hpp"
#include "run/plot.hpp"
#include "run/render_run.hpp"
#include "run/replay.hpp"
#include "run/report.hpp"
#include "run/run.hpp"
#include "run/summary.hpp"
#include "run/sweep.hpp"

using namespace oops;

namespace {

int cmd_exec(const std::string& experiment, int64_t instance, const std::string& domain,
             const std::string& program, Time max_time, bool trace, bool json) {
  Experiment x = load_experiment(experiment);
  size_t family = x.family_of(domain);
  // no --instance: the domain's choice (its family's first instance unless it says otherwise)
  if (instance == 0)
    instance = x.families[family].domain->default_instance(x.families[family].first);
  TableTrace tracer(stdout);
  if (trace) std::printf("%s\n", TableTrace::header().c_str());
  ExecOutcome o = execute_programs(x, split_programs(program), family, instance, max_time,
                                   trace ? &tracer : nullptr);
  const char* outcome = o.stop == Stop::SOLVED      ? "solved"
                        : o.stop == Stop::HALT      ? "halted"
                        : o.stop == Stop::INTERRUPT ? "out of time"
                                                    : "ended";
  if (json) {
    nlohmann::json j = {
        {"outcome", outcome},
        {"reason", o.stop == Stop::HALT ? nlohmann::json(o.reason) : nlohmann::json(nullptr)},
        {"time_units", o.time_units},
        {"steps", o.steps},
        {"domain", x.families[family].domain->name()},
        {"instance", instance},
        {"start", o.start}};
    for (auto& [k, v] : o.results.items()) j[k] = v;
    std::cout << j.dump() << "\n";
  } else {
    std::printf("%s", outcome);
    if (o.stop == Stop::HALT) std::printf(": %s", o.reason.c_str());
    if (o.stop == Stop::REQUEST) std::printf(" (the program asks for a token beyond its end)");
    std::printf("\n%s n = %lld, started at address %lld\ntime units: %lld\ninstructions: %llu\n",
                x.families[family].domain->name().c_str(), static_cast<long long>(instance),
                static_cast<long long>(o.start), static_cast<long long>(o.time_units),
                static_cast<unsigned long long>(o.steps));
    for (auto& [k, v] : o.results.items()) std::printf("%s: %s\n", k.c_str(), v.dump().c_str());
  }
  return o.stop == Stop::SOLVED ? 0 : 1;
}

int cmd_instructions(const std::string& experiment, const std::string& domain) {
  Experiment x = load_experiment(experiment);
  Language lang = x.language();
  size_t family = x.family_of(domain);
  std::vector<Value> pat = x.initial_pattern(lang, family);
  Value sum = 0;
  for (Value v : pat) sum += v;
  std::printf("%s: %d tokens (largest opcode %d); probabilities of the %s tasks\n", x.name.c_str(),
              lang.n_tokens(), lang.max_token(), x.families[family].domain->name().c_str());
  std::printf("%4s  %-10s %-10s %5s %5s  %-10s %s\n", "OC", "NAME", "GROUP", "POPS", "PUSH", "P",
              "COST");
  for (Token z = 1; z <= lang.max_token(); ++z) {
    if (!lang.valid(z)) {
      std::printf("%4d  (unused)\n", z);
      continue;
    }
    const TokenInfo& ti = lang.info(z);
    std::string group, cost = "1", pops = "?", pushes = "?";
    if (ti.op == Op::DECLARED) {
      const DeclaredProgram& d = lang.declared()[ti.aux];
      group = "declared";
      pops = std::to_string(d.m);
      pushes = std::to_string(d.n);
      cost = "1 + body; " + lang.format(d.body);
    } else if (ti.op == Op::DOMAIN) {
      const DomainInstruction& di = lang.domain_ops()[ti.aux];
      group = "domain";
      pops = std::to_string(di.pops);
      pushes = std::to_string(di.pushes);
      cost = "1; " + di.help;
    } else {
      for (const PrimitiveInfo& p : primitives())
        if (p.op == ti.op) {
          group = p.group;
          pops = std::to_string(p.pops);
          pushes = p.pushes < 0 ? "var" : std::to_string(p.pushes);
        }
      switch (ti.op) {
        case Op::POWR:
          cost = "y";
          break;
        case Op::CPN:
        case Op::CPNB:
        case Op::MVN:
          cost = "n";
          break;
        case Op::GETQ:
        case Op::BOOSTQ:
          cost = "program length";
          break;
        case Op::INSQ:
          cost = "length + cells shifted";
          break;
        case Op::FIND:
          cost = "cells inspected";
          break;
        case Op::DELN:
          cost = "cells moved";
          break;
        case Op::PUSHPAT:
          cost = "number of tokens";
          break;
        case Op::EXEC:
          cost = "1 + cost of instruction n";
          break;
        default:
          break;
      }
    }
    std::printf("%4d  %-10s %-10s %5s %5s  %-10.6f %s\n", z, ti.name.c_str(), group.c_str(),
                pops.c_str(), pushes.c_str(),
                static_cast<double>(pat[z]) / static_cast<double>(sum), cost.c_str());
  }
  return 0;
}

int cmd_plot(const std::string& dir) {
  for (const Plot& p : write_plots(dir)) std::printf("%s\n", p.file.c_str());
  return 0;
}

int cmd_report(const std::string& dir, const std::string& out) {
  std::printf("%s\n", write_report(dir, out).c_str());
  return 0;
}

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

struct RenderArgs {
  std::string dir, experiment, program, domain;
  int64_t task = 0, instance = 0;
  bool task_given = false, instance_given = false;
  Time max_time = 100000;
  int64_t snapshots = 40;
  render::RenderOptions opt;
};

const char* outcome_text(Stop s) {
  return s == Stop::SOLVED      ? "solved"
         : s == Stop::HALT      ? "halted"
         : s == Stop::INTERRUPT ? "out of time"
                                : "ended";
}

// `oops render DIR --task K` or `oops render --experiment E --program P`
int cmd_render(RenderArgs a) {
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
  a.opt.max_snapshots = static_cast<size_t>(a.snapshots);

  if (from_run) {
    RunTask rt = load_run_task(a.dir, static_cast<size_t>(a.task));
    if (a.opt.png.empty()) {
      // DIR/render/task-K.png, in a folder made only once the video (if any) can be made too
      render::RenderOptions video_only;
      video_only.video = a.opt.video;
      render::check_outputs(video_only);
      const std::string out = a.dir + "/render";
      std::error_code ec;
      std::filesystem::create_directories(out, ec);
      if (ec) throw Error(out + ": cannot create (" + ec.message() + ")");
      a.opt.png = out + "/task-" + std::to_string(a.task) + ".png";
    }
    render::RenderResult r =
        render::render_run(rt.x, rt.setup, rt.family, rt.instance, rt.T, a.opt);
    const nlohmann::json& res = r.outcome.results;
    // the domain words its results (render::Drawable; render_run has checked that it is one)
    const auto& drawable = dynamic_cast<const render::Drawable&>(*rt.x.families[rt.family].domain);
    std::printf("task %lld (%s): %s, from address %lld\n", static_cast<long long>(a.task),
                rt.record.value("name", std::string()).c_str(),
                rt.record.value("program", std::string()).c_str(),
                static_cast<long long>(rt.setup.start));
    std::printf("%s: %s (required %s), %.1f s simulated\n", outcome_text(r.outcome.stop),
                drawable.drawn_text(res).c_str(), drawable.required_text(res).c_str(),
                r.simulated_s);
    // the replay is deterministic: anything else than the record means a changed model or code
    if (r.outcome.stop != Stop::SOLVED || !drawable.replays(res, rt.record))
      std::fprintf(stderr,
                   "oops: warning: the replay differs from %s/summary.json (%s there): "
                   "was the model or oops changed since the run?\n",
                   a.dir.c_str(), drawable.recorded_text(rt.record).c_str());
    std::printf("wrote %s (%zu of %zu snapshots)\n", a.opt.png.c_str(), r.shown, r.snapshots);
    if (!a.opt.video.empty())
      std::printf("wrote %s (%d frames)\n", a.opt.video.c_str(), r.video_frames);
    return 0;
  }

  Experiment x = load_experiment(a.experiment);
  const size_t family = x.family_of(a.domain);
  if (!a.instance_given)
    a.instance = x.families[family].domain->default_instance(x.families[family].first);
  std::optional<ProgramSetup> s;
  try {
    s.emplace(setup_programs(x, split_programs(a.program)));
  } catch (const Error& e) {
    throw Error(std::string("render: --program: ") + e.what());
  }
  render::RenderResult r = render::render_run(x, *s, family, a.instance, a.max_time, a.opt);
  const nlohmann::json& res = r.outcome.results;
  std::printf("%s", outcome_text(r.outcome.stop));
  if (r.outcome.stop == Stop::HALT) std::printf(": %s", r.outcome.reason.c_str());
  const auto& drawable = dynamic_cast<const render::Drawable&>(*x.families[family].domain);
  std::printf("\n%s (n = %lld: %s required), %.1f s simulated\n", drawable.drawn_text(res).c_str(),
              static_cast<long long>(a.instance), drawable.required_text(res).c_str(),
              r.simulated_s);
  if (!a.opt.png.empty())
    std::printf("wrote %s (%zu of %zu snapshots)\n", a.opt.png.c_str(), r.shown, r.snapshots);
  if (!a.opt.video.empty())
    std::printf("wrote %s (%d frames)\n", a.opt.video.c_str(), r.video_frames);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"oops: the Optimal Ordered Problem Solver"};
  app.require_subcommand(1);

  std::string experiment, domain, program;
  int64_t instance = 0;  // 0: not given
  Time max_time = 100000000000;
  bool trace = false, json = false;
  CLI::App* exec = app.add_subcommand("exec", "run a program on one task instance");
  exec->add_option("--experiment,-e", experiment, "experiment name or TOML file")->required();
  exec->add_option("--instance,-n", instance,
                   "instance size (n of 1^n2^n, number of Hanoi disks, ...; default: the domain's "
                   "choice, usually the family's first instance)")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 40));
  exec->add_option("--domain", domain, "which task family of the experiment (default: its last)");
  exec->add_option("--max-time", max_time, "time limit in units")
      ->check(kTimeUnits)
      ->capture_default_str();
  exec->add_flag("--trace", trace, "print every executed instruction like the paper's Table 1");
  exec->add_flag("--json", json, "print the outcome as one JSON object");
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
  runc->add_option("--out", out_dir, "run directory (default: a new directory under runs/)");
  runc->add_option("--tasks", max_tasks, "stop after N tasks")->check(kAtLeastOne);
  runc->add_flag("--lsearch", lsearch, "non-incremental LSEARCH baseline: no reuse of solutions");
  runc->add_flag("--quiet,-q", quiet, "no per-task lines");
  runc->add_option("--threads,-j", threads, "search threads (the results do not depend on it)")
      ->check(CLI::Range(1, 256));

  CLI::App* resume =
      app.add_subcommand("resume", "continue a stopped or killed run from its checkpoint");
  resume->add_option("dir", run_dir, "run directory")->required();
  resume->add_option("--tasks", max_tasks, "stop once N tasks are done in all")->check(kAtLeastOne);
  resume->add_flag("--quiet,-q", quiet, "no per-task lines");
  resume->add_option("--threads,-j", threads, "search threads (the results do not depend on it)")
      ->check(CLI::Range(1, 256));

  CLI::App* show = app.add_subcommand("show", "print a run directory's summary as a table");
  show->add_option("dir", run_dir, "run directory")->required();

  CLI::App* plot = app.add_subcommand(
      "plot", "draw a run directory's per-task charts as DIR/plots/*.png (gnuplot)");
  plot->add_option("dir", run_dir, "run directory")->required();

  std::string report_out;
  CLI::App* report =
      app.add_subcommand("report", "write a run directory's report: one self-contained HTML page");
  report->add_option("dir", run_dir, "run directory")->required();
  report->add_option("--out", report_out, "the HTML file (default: DIR/report.html)");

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
                   "the filmstrip PNG (default for a run: DIR/render/task-K.png)");
  rend->add_option("--video", ra.opt.video,
                   "also a video of the whole motion: FILE.mp4 or FILE.gif (needs ffmpeg)");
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
    if (*exec) return cmd_exec(experiment, instance, domain, program, max_time, trace, json);
    if (*instr) return cmd_instructions(experiment, domain);
    if (*runc) {
      Experiment x = load_experiment(experiment);
      if (lsearch) x.search.incremental = false;
      RunOptions opt;
      opt.out_dir = out_dir;
      opt.max_tasks = max_tasks;
      opt.progress = isatty(2);
      opt.quiet = quiet;
      opt.catch_signals = true;
      opt.threads = threads;
      std::string dir = run_experiment(x, opt);
      std::printf("run directory: %s\n", dir.c_str());
      return stop_signal() ? 128 + stop_signal() : 0;  // as a shell reports a command it stopped
    }
    if (*resume) {
      RunOptions opt;
      opt.max_tasks = max_tasks;
      opt.progress = isatty(2);
      opt.quiet = quiet;
      opt.catch_signals = true;
      opt.threads = threads;
      resume_experiment(run_dir, opt);
      return stop_signal() ? 128 + stop_signal() : 0;
    }
    if (*rend) {
      ra.task_given = rend_task->count() > 0;
      ra.instance_given = rend_instance->count() > 0;
      return cmd_render(ra);
    }
    if (*bench) return run_bench(bench_opt, stdout);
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
  } catch (const std::exception& e) {
    // not expected (a file system or JSON failure the code did not foresee): still one line
    print_error(e.what());
    return 2;
  }
  return 0;
}
