// libFuzzer targets: checkpoint.json as oops resume reads and restores it. checkpoint_fuzz gives
// each input the checksum of its body first (so that mutations reach the fields),
// checkpoint_raw_fuzz (OOPS_FUZZ_RAW_CHECKSUM) leaves it as it is. The case and its rule are in
// loader_harness.hpp.
#include "loader_harness.hpp"

#ifndef OOPS_FUZZ_RAW_CHECKSUM
#define OOPS_FUZZ_RAW_CHECKSUM 0
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  return oops::fuzz::report(OOPS_FUZZ_RAW_CHECKSUM ? "checkpoint_raw_fuzz" : "checkpoint_fuzz",
                            oops::fuzz::checkpoint_case(in, !OOPS_FUZZ_RAW_CHECKSUM));
}
