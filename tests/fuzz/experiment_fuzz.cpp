// libFuzzer target: experiment files: TOML text -> Experiment, its language, model and searcher.
// The case and its rule are in loader_harness.hpp.
#include "loader_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  return oops::fuzz::report("experiment_fuzz", oops::fuzz::experiment_case(in));
}
