// checkpoint.json (docs/runs.md): all that `oops resume` needs to continue a run exactly (the
// search state, the finished tasks' entries, the run's --tasks), checksummed and written
// atomically at every phase and task boundary.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "experiment/experiment.hpp"
#include "search/search.hpp"

namespace oops {

// The search state as the checkpoint holds it (its "search" object).
void to_json(nlohmann::json& j, const SearchState& st);
void from_json(const nlohmann::json& j, SearchState& st);

// DIR/checkpoint.json
std::string checkpoint_path(const std::string& dir);
// Writes DIR/checkpoint.json for the search `s` of `x` at its current boundary: its state, the
// task_json() entries of the finished tasks and the run's --tasks (0: none).
void write_checkpoint(const std::string& dir, const Experiment& x, const Searcher& s,
                      const nlohmann::json& tasks, size_t max_tasks);
// Reads and checks DIR/checkpoint.json; returns its body without the checksum ("search",
// "results", "max_tasks", ...). Throws Error naming the file if it cannot be read, is not JSON, its
// checksum does not match, or it is of another format version or of another (or a changed)
// experiment.
nlohmann::json read_checkpoint(const std::string& dir, const Experiment& x);

}  // namespace oops
