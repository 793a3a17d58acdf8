// The oops command line: thin, parses flags and calls the library.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "run/exec.hpp"
#include "run/experiment.hpp"
#include "run/plot.hpp"
#include "run/report.hpp"
#include "run/run.hpp"
#include <unistd.h>

using namespace oops;

namespace {

int cmd_exec(const std::string& experiment, int64_t instance, const std::string& domain,
             const std::string& program, Time max_time, bool trace, bool json) {
  Experiment x = load_experiment(experiment);
  size_t family = x.family_of(domain);
  // no --instance: the domain's choice (its family's first instance unless it says otherwise)
  if (instance == 0) instance = x.families[family].domain->default_instance(x.families[family].first);
  TableTrace tracer(stdout);
  if (trace) std::printf("%s\n", TableTrace::header().c_str());
  ExecOutcome o = execute_programs(x, split_programs(program), family, instance, max_time,
                                   trace ? &tracer : nullptr);
  const char* outcome = o.stop == Stop::SOLVED      ? "solved"
                        : o.stop == Stop::HALT      ? "halted"
                        : o.stop == Stop::INTERRUPT ? "out of time"
                                                    : "ended";
  if (json) {
    nlohmann::json j = {{"outcome", outcome},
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
  std::printf("%4s  %-10s %-10s %5s %5s  %-10s %s\n", "OC", "NAME", "GROUP", "POPS", "PUSH", "P", "COST");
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
        case Op::POWR: cost = "y"; break;
        case Op::CPN: case Op::CPNB: case Op::MVN: cost = "n"; break;
        case Op::GETQ: case Op::BOOSTQ: cost = "program length"; break;
        case Op::INSQ: cost = "length + cells shifted"; break;
        case Op::FIND: cost = "cells inspected"; break;
        case Op::DELN: cost = "cells moved"; break;
        case Op::PUSHPAT: cost = "number of tokens"; break;
        case Op::EXEC: cost = "1 + cost of instruction n"; break;
        default: break;
      }
    }
    std::printf("%4d  %-10s %-10s %5s %5s  %-10.6f %s\n", z, ti.name.c_str(), group.c_str(),
                pops.c_str(), pushes.c_str(), static_cast<double>(pat[z]) / static_cast<double>(sum),
                cost.c_str());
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
  exec->add_option("--max-time", max_time, "time limit in units")->check(CLI::Range(Time{1}, INT64_MAX));
  exec->add_flag("--trace", trace, "print every executed instruction like the paper's Table 1");
  exec->add_flag("--json", json, "print the outcome as one JSON object");
  exec->add_option("program", program, "program text; 'p1 | p2 | p3' freezes p1, p2 and runs p3")->required();

  CLI::App* instr = app.add_subcommand("instructions", "list an experiment's opcode table");
  instr->add_option("experiment", experiment, "experiment name or TOML file")->required();
  instr->add_option("--domain", domain, "whose initial probabilities to show");

  std::string out_dir, run_dir;
  size_t max_tasks = 0;
  int threads = 1;
  bool lsearch = false, quiet = false;
  CLI::App* runc = app.add_subcommand("run", "run an experiment's task sequence (OOPS search)");
  runc->add_option("experiment", experiment, "experiment name (experiments/NAME.toml) or TOML file")->required();
  runc->add_option("--out", out_dir, "run directory (default: a new directory under runs/)");
  runc->add_option("--tasks", max_tasks, "stop after N tasks")->check(kAtLeastOne);
  runc->add_flag("--lsearch", lsearch, "non-incremental LSEARCH baseline: no reuse of solutions");
  runc->add_flag("--quiet,-q", quiet, "no per-task lines");
  runc->add_option("--threads,-j", threads, "search threads (the results do not depend on it)")
      ->check(CLI::Range(1, 256));

  CLI::App* resume = app.add_subcommand("resume", "continue a stopped or killed run from its checkpoint");
  resume->add_option("dir", run_dir, "run directory")->required();
  resume->add_option("--tasks", max_tasks, "stop once N tasks are done in all")->check(kAtLeastOne);
  resume->add_flag("--quiet,-q", quiet, "no per-task lines");
  resume->add_option("--threads,-j", threads, "search threads (the results do not depend on it)")
      ->check(CLI::Range(1, 256));

  CLI::App* show = app.add_subcommand("show", "print a run directory's summary as a table");
  show->add_option("dir", run_dir, "run directory")->required();

  CLI::App* plot = app.add_subcommand("plot", "draw a run directory's per-task charts as DIR/plots/*.png (gnuplot)");
  plot->add_option("dir", run_dir, "run directory")->required();

  std::string report_out;
  CLI::App* report = app.add_subcommand("report", "write a run directory's report: one self-contained HTML page");
  report->add_option("dir", run_dir, "run directory")->required();
  report->add_option("--out", report_out, "the HTML file (default: DIR/report.html)");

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
      return 0;
    }
    if (*resume) {
      RunOptions opt;
      opt.max_tasks = max_tasks;
      opt.progress = isatty(2);
      opt.quiet = quiet;
      opt.catch_signals = true;
      opt.threads = threads;
      resume_experiment(run_dir, opt);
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
