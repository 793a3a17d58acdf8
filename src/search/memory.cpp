#include "search/memory.hpp"

#include <algorithm>
#include <cstdio>
#include <utility>
#include <vector>

#include "machine/tape.hpp"

namespace oops {

namespace {

uint64_t tape_bytes(const Experiment& x, int32_t max_token, const TaskFamily& f, int64_t n) {
  return static_cast<uint64_t>(Tape::cells_for(x.limits, max_token, f.domain->state_cells(n))) *
         sizeof(Cell);
}

// the [limits] key whose cells make up most of a tape
std::string largest_limit(const Limits& l, int32_t max_token) {
  const std::pair<const char*, int64_t> weights[] = {{"ds", l.ds},
                                                     {"Ds", l.Ds},
                                                     {"cs", 3 * l.cs},
                                                     {"fns", 3 * l.fns},
                                                     {"pats", l.pats * (int64_t{max_token} + 2)}};
  return std::max_element(std::begin(weights), std::end(weights),
                          [](const auto& a, const auto& b) { return a.second < b.second; })
      ->first;
}

}  // namespace

MemoryEstimate estimate_memory(const Experiment& x, int threads, size_t max_tasks) {
  const int32_t max_token = x.language().max_token();
  MemoryEstimate e;
  // every searcher (the driver, and each worker thread) keeps a tape for each task it reached,
  // but of separate problems (Domain::separate_instances) only the current task's
  uint64_t bytes = 0, tapes = 0, separate_bytes = 0, separate_tapes = 0;
  size_t left = max_tasks ? max_tasks : SIZE_MAX;
  for (const TaskFamily& f : x.families) {
    const bool adaptive = f.domain->adaptive();
    const int64_t count = adaptive
                              ? static_cast<int64_t>(max_tasks ? max_tasks : kAdaptiveTasksAssumed)
                              : f.last - f.first + 1;
    for (int64_t k = 0; k < count && left > 0; ++k, --left) {
      // an adaptive family's later instances are not known yet: its first stands for them
      const int64_t n = adaptive ? f.first : f.first + k;
      uint64_t task_bytes = 0, task_tapes = 0;
      for (int64_t t : f.domain->tapes(n)) {  // a task's tapes (an examples problem's examples)
        const uint64_t tape = tape_bytes(x, max_token, f, t);
        task_bytes += tape;
        ++task_tapes;
        e.largest_tape = std::max(e.largest_tape, tape);
      }
      if (f.domain->separate_instances()) {
        separate_bytes = std::max(separate_bytes, task_bytes);
        separate_tapes = std::max(separate_tapes, task_tapes);
      } else {
        bytes += task_bytes;
        tapes += task_tapes;
      }
    }
  }
  bytes += separate_bytes;
  tapes += separate_tapes;
  e.searchers = threads > 1 ? 1 + threads : 1;
  e.bytes = static_cast<uint64_t>(e.searchers) * bytes;
  e.tapes = static_cast<uint64_t>(e.searchers) * tapes;
  e.largest_limit = largest_limit(x.limits, max_token);
  return e;
}

MemoryEstimate estimate_task_memory(const Experiment& x, size_t family, int64_t n) {
  const int32_t max_token = x.language().max_token();
  MemoryEstimate e;
  // oops exec makes one tape at a time, of the task's tapes and those held out
  const TaskFamily& f = x.families.at(family);
  std::vector<int64_t> tapes = f.domain->tapes(n);
  for (int64_t t : f.domain->held_out(n)) tapes.push_back(t);
  for (int64_t t : tapes) e.largest_tape = std::max(e.largest_tape, tape_bytes(x, max_token, f, t));
  e.bytes = e.largest_tape;
  e.tapes = 1;
  e.largest_limit = largest_limit(x.limits, max_token);
  return e;
}

std::string bytes_text(uint64_t bytes) {
  const char* units[] = {"B", "kiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1024 && u < 6) {
    v /= 1024;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, u == 0 || v >= 100 ? "%.0f %s" : "%.1f %s", v, units[u]);
  return buf;
}

}  // namespace oops
