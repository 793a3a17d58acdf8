// libFuzzer target: summary.json as oops show reads and prints it, with the scorecard. The case and
// its rule are in loader_harness.hpp.
#include "loader_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  return oops::fuzz::report("summary_fuzz", oops::fuzz::summary_case(in));
}
