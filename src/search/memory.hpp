// How much memory a run's tapes may take, from the experiment's limits, before it starts
// (docs/reliability.md, "Bounds").
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "experiment/experiment.hpp"

namespace oops {

// The worst case of a run's tapes: every cell of every tape in use. Calloc'ed tapes cost nothing
// until used, but a long search does reach it: a prefix that pushes until ds is full touches all
// of ds, and the pages stay. The undo log, the code and a domain's world (e.g. MuJoCo's data,
// some hundred kB per tape) come on top.
struct MemoryEstimate {
  uint64_t bytes = 0;         // all tapes of all searchers
  uint64_t largest_tape = 0;  // bytes of the largest one
  uint64_t tapes = 0;         // tapes held at once, all searchers together
  int searchers = 1;          // the driver, and one per worker thread when threads > 1
  std::string largest_limit;  // the [limits] key that weighs most in a tape: "ds", "Ds", …
};

// For a run of `x` with `threads` search threads over its first `max_tasks` tasks (0: all; an
// adaptive family, whose length is not known in advance, counts as kAdaptiveTasksAssumed tasks
// when max_tasks is 0).
MemoryEstimate estimate_memory(const Experiment& x, int threads, size_t max_tasks);
constexpr size_t kAdaptiveTasksAssumed = 16;
// For one task's tape: instance n of family `family` (oops exec, oops render).
MemoryEstimate estimate_task_memory(const Experiment& x, size_t family, int64_t n);

// "1.5 GiB", "512 MiB", "17 kiB": a number of bytes in words
std::string bytes_text(uint64_t bytes);

}  // namespace oops
