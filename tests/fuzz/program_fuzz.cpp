// libFuzzer target: program text as oops exec takes it (byte 0 picks the experiment and instance).
// The case and its rule are in loader_harness.hpp.
#include "loader_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  return oops::fuzz::report("program_fuzz", oops::fuzz::program_case(in));
}
