// What identifies the sources this binary was built from (cmake/source_id.cmake writes it at build
// time): the MPI backend's ranks must agree on it (mpi.cpp, build_id()).
#pragma once

namespace oops {

extern const char* const kSourceId;  // the SHA-256 of src/ and apps/, in hex

}  // namespace oops
