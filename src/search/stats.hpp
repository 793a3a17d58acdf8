// The search's counters (docs/search.md, "Counts"): plain data, shared by Try, the driver, the
// phase backends and the merge of a parallel phase.
#pragma once

#include <cstdint>
#include <functional>

#include "core/types.hpp"

namespace oops {

// a op b field by field, for a record with a field list (SearchStats, Work)
template <class R, class Op>
R combine_fields(const R& a, const R& b, Op op) {
  R r = a;
  R::fields([&](const char*, auto& x, const auto& y) { x = op(x, y); }, r, b);
  return r;
}

struct SearchStats {
  uint64_t try_calls = 0;     // Try invocations (docs/search.md, "Counts")
  uint64_t tests = 0;         // Try invocations that executed at least one instruction
  uint64_t instructions = 0;  // instructions executed
  Time time_units = 0;        // virtual time charged, summed over all prefixes

  // The list of the counters, with their names in the run files: calls f(name, c.field...) for
  // each field, in the order above, with that field of each of `c` (none: f(name) alone). Their
  // JSON (put_fields, search.hpp), the sums and the checks walk it rather than name the fields
  // again.
  template <class F, class... C>
  static void fields(F&& f, C&... c) {
    f("try_calls", c.try_calls...);
    f("tests", c.tests...);
    f("instructions", c.instructions...);
    f("time_units", c.time_units...);
  }
  SearchStats operator+(const SearchStats& o) const {
    return combine_fields(*this, o, std::plus<>());
  }
  SearchStats operator-(const SearchStats& o) const {
    return combine_fields(*this, o, std::minus<>());
  }
  bool operator==(const SearchStats&) const = default;
};

}  // namespace oops
