// `oops run` and `oops show`: a run is a directory (docs/runs.md) holding summary.json (the
// experiment and one entry per task) and events.jsonl (one JSON object per search event).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiment/experiment.hpp"
#include "search/search.hpp"

namespace oops {

struct RunOptions {
  std::string out_dir;         // empty: a new directory under runs/
  bool catch_signals = false;  // SIGINT/SIGTERM stop the search cleanly (the CLI sets this)
  size_t max_tasks = 0;        // 0: the whole task sequence
  bool progress = false;       // live one-line progress display on stderr
  bool quiet = false;          // no per-task lines on stdout
  int threads = 1;             // search threads; results do not depend on it
  // bytes the run's tapes may take at most (0: this machine's memory), checked before it starts
  // against the estimate from the experiment's limits (run/memory_budget.hpp)
  uint64_t memory_budget = 0;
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

// The summary of a search so far (deterministic except the wall_s fields); `tasks` holds the
// task_json() entries of the finished tasks.
nlohmann::json make_summary(const Searcher& s, const nlohmann::json& tasks);
nlohmann::json task_json(const Language& lang, const TaskResult& r);

// Reads a run directory's summary.json; throws Error naming the file if the directory or the file
// is missing, unreadable, not JSON, or lacks the experiment or the task list.
nlohmann::json read_summary(const std::string& dir);
// Prints a run directory's summary.json as a table; throws Error if it is missing or malformed.
void show_run(const std::string& dir, std::FILE* out);

// Writes `text` to `path` atomically (temporary file, fsync, rename).
void write_file_atomic(const std::string& path, const std::string& text);

}  // namespace oops
