// Prints the outcome of a parser or loader target's case for each file given, in the form a kept
// regression case's CASE.expect holds (tests/fuzz/regressions/<target>/):
//   build-fuzz/tests/fuzz/fuzz_outcome checkpoint build-fuzz/findings/checkpoint/crash-*
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "loader_harness.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: fuzz_outcome TARGET FILE...\n");
    return 2;
  }
  for (int k = 2; k < argc; ++k) {
    std::ifstream in(argv[k], std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    std::printf("%s\n", to_string(oops::fuzz::run_case(argv[1], bytes)).c_str());
  }
  return 0;
}
