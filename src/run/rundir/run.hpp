// `oops run` and `oops resume`: the run loop, which searches an experiment's task sequence and
// keeps its run directory (docs/runs.md): events.jsonl (one JSON object per search event), the
// checkpoint (run/rundir/checkpoint.hpp) and the summary (run/rundir/summary.hpp).
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "experiment/experiment.hpp"

namespace oops {

class Cluster;

struct RunOptions {
  std::string out_dir;         // empty: a new directory under runs/
  bool catch_signals = false;  // SIGINT/SIGTERM stop the search cleanly (the CLI sets this)
  size_t max_tasks = 0;        // 0: the whole task sequence
  bool progress = false;       // live one-line progress display on stderr
  bool quiet = false;          // no per-task lines on stdout
  int threads = 1;             // search threads; results do not depend on it
  // bytes the run's tapes may take at most (0: this machine's memory), checked before it starts
  // against the estimate from the experiment's limits (run/rundir/memory_budget.hpp)
  uint64_t memory_budget = 0;
  // the notes on stderr: the stop ("continue with: oops resume DIR") and resume's (off: the
  // Python module, which raises or returns instead)
  bool notices = true;
  // Called with every event as it is written to events.jsonl, and with {"event": "progress", ...}
  // (task, T, tests, time_units) at most five times a second while a phase runs; in the thread
  // that called run_experiment/resume_experiment. Returning false stops the run as a signal does
  // (the last checkpoint is kept).
  std::function<bool(const nlohmann::json&)> on_event;
  // How phases are split into jobs (none: the defaults, search/backend.hpp): phases with
  // a budget P*T below split_budget run unsplit, and subtrees below split_fraction of a phase's
  // probability become jobs. Results do not depend on them (docs/cluster.md).
  std::optional<double> split_fraction, split_budget;
  // A file to append each split half phase's job costs to (run/rundir/job_log.hpp; empty: none).
  std::string job_log;
  // Search the split phases as on this many workers, one at a time in virtual time, the job log
  // recording how long each half would take (Parallelism::simulated_workers; 0: off).
  int simulate_workers = 0;
  // An MPI cluster whose rank 0 this process is (docs/cluster.md): the large phases are searched
  // on all its ranks. nullptr: this process alone.
  Cluster* cluster = nullptr;
};

// Runs the experiment's task sequence, writing the run directory (summary.json, events.jsonl,
// experiment.toml and checkpoint.json); returns its path. Refuses a directory that exists and is
// not empty. A SIGINT or SIGTERM stops the search at once and keeps the last checkpoint.
std::string run_experiment(const Experiment& x, const RunOptions& opt);
// Continues the run in `dir` from its checkpoint (written at every task and phase boundary);
// the finished run's summary.json equals that of an uninterrupted run except wall times.
// Throws Error if the directory, its experiment copy or its checkpoint is missing, corrupted or
// of another experiment or format version.
// A directory without a checkpoint (stopped before its first) starts its run again; a run that
// has nothing left to do (finished, or at its --tasks) writes summary.json again and says so.
// One process at a time drives a run directory: another gets an Error.
void resume_experiment(const std::string& dir, const RunOptions& opt);
// The signal (SIGINT or SIGTERM) that stopped the last run_experiment or resume_experiment with
// catch_signals, or 0 if none did.
int stop_signal();

}  // namespace oops
