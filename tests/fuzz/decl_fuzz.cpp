// libFuzzer target: decl() declarations and bodies in symmetry.toml's language (byte 0 picks the
// form). The case and its rule are in loader_harness.hpp.
#include "loader_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  return oops::fuzz::report("decl_fuzz", oops::fuzz::decl_case(in));
}
