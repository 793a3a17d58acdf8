// Small types shared by every part of oops.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace oops {

using Value = int64_t;  // a tape cell; arithmetic overflow is illegal use (halts the prefix)
using Token = int32_t;  // an instruction number, 1..max_token
using Addr = int64_t;   // unified code address: a > 0 is q[a]; a < 0 is the data-stack cell ds[-a]
using Time = int64_t;   // virtual time in the cost model's units, never wall-clock time

// A configuration, program text or file that cannot be used. The message names what is wrong.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace oops
