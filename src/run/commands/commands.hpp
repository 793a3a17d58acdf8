// The bodies of the oops commands, one file each in src/run/commands/: apps/oops/main.cpp parses
// and checks the arguments, then calls one of these (or run_bench, bench.hpp; run_sweep,
// sweep.hpp). Each prints to stdout and returns the exit status; a failure is an Error.
#pragma once

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "render/render.hpp"
#include "run/analysis/exec.hpp"
#include "run/rundir/run.hpp"

namespace oops {

// `oops exec`: runs `program` ('p1 | p2 | p3' freezes p1 and p2) on one instance (0: the domain's
// choice) and prints the outcome (as JSON with `json`) and, with `trace`, every instruction.
// 0 if it solved the task, else 1.
// `memory`: the --memory budget in bytes (0: this machine's), checked before it runs.
int cmd_exec(const std::string& experiment, int64_t instance, const std::string& domain,
             const std::string& program, Time max_time, bool trace, bool json, uint64_t memory);
// `oops exec --json`'s object: for a task of one tape, the outcome, its reason, time units,
// steps, domain, instance, start, and the domain's results beside them; for a task of several
// tapes or with held-out ones, "solved" or "not solved", the training and held_out counts, and
// each tape's run in `tapes`.
nlohmann::json exec_json(const Experiment& x, size_t family, int64_t instance, const TaskRun& r);

// One row of `oops instructions`: an opcode that has a token, with its stack effect, the initial
// probability of its token in the family's tasks, and its cost as the table gives it.
struct InstructionRow {
  Token opcode = 0;
  std::string name, group, pops, pushes, cost;  // pushes "var": it depends on its operands
  double probability = 0;
};
std::vector<InstructionRow> instruction_rows(const Experiment& x, size_t family);
// `oops instructions`: the opcode table of an experiment, with the initial probabilities of a
// family's tasks.
int cmd_instructions(const std::string& experiment, const std::string& domain);
// `oops options`: the options a domain's [[tasks]] entry takes (Domain::options), each with its
// default, what it means and what it must be; one JSON object a line with `json`.
int cmd_options(const std::string& domain, bool json);
// `oops run` (LSEARCH instead of OOPS with `lsearch`) and `oops resume`: 128 + the signal that
// stopped the run, as a shell reports a command it stopped, else 0.
int cmd_run(const std::string& experiment, bool lsearch, const RunOptions& opt);
int cmd_resume(const std::string& dir, const RunOptions& opt);
// `oops plot` and `oops report`: print the files written.
int cmd_plot(const std::string& dir);
int cmd_report(const std::string& dir, const std::string& out);

struct RenderArgs {
  std::string dir, experiment, program, domain;
  int64_t task = 0, instance = 0;
  bool task_given = false, instance_given = false;
  Time max_time = 100000;
  int64_t snapshots = 40;
  render::RenderOptions opt;
};
// `oops render DIR --task K` or `oops render --experiment E --program P`, its arguments checked
// (main.cpp).
int cmd_render(RenderArgs a);

// Prints a run directory's summary.json as a table; throws Error if it is missing or malformed.
void show_run(const std::string& dir, std::FILE* out);

struct ScalingOptions {
  std::vector<int> ranks = {2, 4, 8, 16, 32, 64, 128, 256, 512, 1024};
  int threads = 1;           // worker threads per simulated rank
  bool wall = false;         // replay the wall seconds instead of the time units
  double latency_s = 20e-6;  // one message (in units: at the log's own units per second)
  int min_log2_T = 0;        // only phases with T >= 2^min_log2_T
};
// `oops scaling`: per phase (its halves one after the other), the sequential work, jobs, the
// largest job's share, and for each N the replay's speed-up, efficiency and balance.
int cmd_scaling(const std::string& path, const ScalingOptions& opt, std::FILE* out);

}  // namespace oops
