// Numbers as the commands print them: a phase's T and a count in a few characters.
#pragma once

#include <string>

#include "core/types.hpp"

namespace oops {

// The k of the phase of T: the least k (at most 62) with 2^k >= T.
int phase_exponent(Time T);
// "2^k", k = phase_exponent(T).
std::string phase_text(Time T);
// v in at most four digits and a unit: 950, 12.3k, 4.5M, 1.25G.
std::string si(double v);

}  // namespace oops
