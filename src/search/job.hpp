// The pieces of a split phase as plain data (docs/search.md, "Phase backends"): what every worker
// of a phase needs, one job, and its result. No pointers into a searcher, so that a backend may
// copy them to another thread or send them to another process.
#pragma once

#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/types.hpp"
#include "experiment/experiment.hpp"
#include "machine/model.hpp"
#include "search/stats.hpp"

namespace oops {

// One half of a phase as the coordinator searches it: the code and programs it starts from, the
// tasks, T, and the root of its Try. A worker made from the same experiment and given this
// searches every job of the phase exactly as the coordinator would.
struct PhaseSetup {
  FrozenCode frozen;        // the coordinator's; the root is its end
  Addr running_start = 0;   // the start the tapes were initialised for
  std::vector<Task> tasks;  // the task list so far (an adaptive family grows it)
  Time T = 0;
  Addr root = 0;  // the Try's qp
  std::vector<size_t> ring;
  size_t first = 0;  // the ring's task that runs first
  double P = 0;      // the root's probability
  bool continue_root = true;
};

// A job: the prefix q[root+1..qp] from the phase's root to a parent, and a batch of that parent's
// children (in ascending token order) whose subtrees the job searches, in the order the sequential
// search would; or, with no batch, every child of that parent after the token `after` (the part
// of a job that a worker gave away, JobWalk::give_part).
//
// Its key, its place in the sequential order, is kept beside it (JobQueue); the keys in
// [key, end) are its own: the parts it gives away take keys in between, so that they sort after
// what it keeps and before the next job. The coordinator's job i has the key i << kJobKeyBits.
inline constexpr int kJobKeyBits = 40;
// Whether a key is a part's (not the coordinator's own job's), and which of the coordinator's
// jobs its keys belong to.
inline bool is_part_key(uint64_t key) { return (key & ((uint64_t{1} << kJobKeyBits) - 1)) != 0; }
inline uint64_t handed_out_job(uint64_t key) { return key >> kJobKeyBits; }
struct Job {
  std::vector<Token> path;
  std::vector<Token> batch;
  Token after = 0;     // with no batch: the children after it (0: all of them)
  uint64_t end = 0;    // the end of its keys
  SearchStats before;  // the coordinator's counters when it handed the job out (for the merge)
};

// What a worker reports for one job.
struct JobResult {
  bool finished = false;  // false: cancelled or stopped before its end (its counters are partial)
  bool solved = false;
  SearchStats stats;                    // the counters of the job's subtrees
  std::vector<Token> solution;          // q[root+1 .. a_frozen] when solved
  std::vector<nlohmann::json> results;  // the solved tapes' results, by task (when solved)
  double wall_s = 0;  // wall seconds the executor spent on it (job logs; never merged)
};

// What one split half phase cost, job by job (docs/cluster.md, "Scaling"): the material of a
// replay on simulated ranks (scaling.hpp). A job's units are its subtrees' virtual time as the
// sequential search counts it; its release is the coordinator's own work (units, and busy wall
// seconds, waits for the executors left out) since the phase began, when it handed the job out.
struct JobCost {
  Time units = 0;
  uint64_t instructions = 0, tests = 0;
  double wall_s = 0;
  Time released_units = 0;
  double released_wall_s = 0;
  bool finished = false;  // false: cut or stopped (its counters are partial)
  bool part = false;      // given away by a running job (JobWalk::give_part)
};
struct SplitPhaseLog {
  Time T = 0;
  Addr root = 0;
  double P = 0, split = 0;  // the half's probability; jobs hold subtrees below `split`
  size_t executors = 0;     // the threads (and senders) that ran the jobs here
  bool solved = false;
  size_t solved_job = SIZE_MAX;  // the job whose solution counts (SIZE_MAX: none, or the
                                 // coordinator's own)
  SearchStats coordinator;       // the coordinator's own work, all of it
  double coordinator_wall_s = 0;
  double wall_s = 0;          // the half phase, start to merge
  std::vector<JobCost> jobs;  // in the sequential order
  // On simulated workers (VirtualClocks): the half's length in time units, and its units as the
  // sequential search counts them (0, 0: not simulated)
  Time simulated_span = 0, sequential_units = 0;
};
using JobLog = std::function<void(const SplitPhaseLog&)>;

}  // namespace oops
