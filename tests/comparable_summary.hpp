// A run's summary.json without what may differ between two runs of one experiment (docs/runs.md):
// wall times, and the work actually executed.
#pragma once

#include <nlohmann/json.hpp>

namespace oops_test {

inline nlohmann::json comparable(nlohmann::json summary) {
  for (auto& t : summary["tasks"]) {
    t.erase("wall_s");
    t.erase("work");
  }
  summary["totals"].erase("wall_s");
  summary["totals"].erase("work");
  return summary;
}

}  // namespace oops_test
