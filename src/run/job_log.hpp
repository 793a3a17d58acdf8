// The job log (docs/cluster.md, "Scaling"): `oops run|resume --job-log FILE` appends one JSON line
// per split half phase, what each of its jobs cost (SplitPhaseLog, search/job.hpp), and `oops
// scaling FILE` replays those costs on simulated ranks (search/scaling.hpp) to tell how the phases
// would scale on a cluster of any size.
#pragma once

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "search/job.hpp"

namespace oops {

// A line of the log: the task, T, the half's root, P and split, the coordinator's own work, and
// per job [units, instructions, tests, wall_s, released_units, released_wall_s, finished].
nlohmann::json job_log_json(const SplitPhaseLog& l, size_t task);

// Appends the lines to FILE, each flushed as it is written (a run may be stopped any time).
class JobLogFile {
 public:
  explicit JobLogFile(const std::string& path);  // throws Error if it cannot be opened
  void write(const SplitPhaseLog& l, size_t task);

 private:
  std::string path_;
  std::ofstream out_;
};

struct LoggedPhase {
  size_t task = 0;
  SplitPhaseLog log;
};
// Reads a job log; a malformed line is an Error naming FILE:LINE and what is wrong.
std::vector<LoggedPhase> read_job_log(const std::string& path);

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
