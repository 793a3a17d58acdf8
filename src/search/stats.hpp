// The search's counters (docs/search.md, "Counts"): plain data, shared by Try, the driver, the
// phase backends and the merge of a parallel phase.
#pragma once

#include <cstdint>

#include "core/types.hpp"

namespace oops {

struct SearchStats {
  uint64_t try_calls = 0;     // Try invocations (docs/search.md, "Counts")
  uint64_t tests = 0;         // Try invocations that executed at least one instruction
  uint64_t instructions = 0;  // instructions executed
  Time time_units = 0;        // virtual time charged, summed over all prefixes

  SearchStats operator+(const SearchStats& o) const {
    return {try_calls + o.try_calls, tests + o.tests, instructions + o.instructions,
            time_units + o.time_units};
  }
  SearchStats operator-(const SearchStats& o) const {
    return {try_calls - o.try_calls, tests - o.tests, instructions - o.instructions,
            time_units - o.time_units};
  }
  bool operator==(const SearchStats&) const = default;
};

}  // namespace oops
