// libFuzzer target: random token programs (with frozen programs, prolongations and nested undo
// marks) for the hanoi experiment's language on 1^n2^n and Hanoi tapes; aborts if an undo does
// not restore the tape, a re-run is not deterministic, or a tape invariant breaks. The input
// format is described in fuzz_harness.hpp.
#include <cstdio>
#include <cstdlib>

#include "fuzz_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string e = oops::fuzz::check_case(data, size);
  if (!e.empty()) {
    std::fprintf(stderr, "interpreter_fuzz: %s\n", e.c_str());
    std::abort();
  }
  return 0;
}
