// `oops run` and `oops show`: a run is a directory (DESIGN principle 7) holding summary.json (the
// experiment and one entry per task) and events.jsonl (one JSON object per search event).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run/experiment.hpp"
#include "search/search.hpp"

namespace oops {

struct RunOptions {
  std::string out_dir;   // empty: a new directory under runs/
  size_t max_tasks = 0;  // 0: the whole task sequence
  bool progress = false; // live one-line progress display on stderr
  bool quiet = false;    // no per-task lines on stdout
};

// Runs the experiment's task sequence, writing the run directory; returns its path.
std::string run_experiment(const Experiment& x, const RunOptions& opt);

// The summary of a search so far (deterministic except the wall_s fields).
nlohmann::json make_summary(const Searcher& s, const std::vector<TaskResult>& results);
nlohmann::json task_json(const Language& lang, const TaskResult& r);

// Prints a run directory's summary.json as a table; throws Error if it is missing or malformed.
void show_run(const std::string& dir, std::FILE* out);

// Writes `text` to `path` atomically (temporary file, fsync, rename).
void write_file_atomic(const std::string& path, const std::string& text);

}  // namespace oops
