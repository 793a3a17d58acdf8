// The pieces of a split phase (job.hpp) as bytes, for a backend that sends them to another
// process (the MPI backend, docs/cluster.md): JSON, encoded as CBOR, which keeps every integer
// and double exactly. decode_* throws Error on bytes that are not what they should be.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "search/job.hpp"

namespace oops {

// Changes whenever what these encode changes; ranks compare it at startup (mpi.cpp).
inline constexpr int kWireVersion = 4;

std::vector<uint8_t> encode(const PhaseSetup& s);
std::vector<uint8_t> encode(const Job& j);
std::vector<uint8_t> encode(const JobResult& r);
PhaseSetup decode_setup(const std::vector<uint8_t>& bytes);
Job decode_job(const std::vector<uint8_t>& bytes);
JobResult decode_result(const std::vector<uint8_t>& bytes);

// A keyed message (a job or its result, with the job's place in the coordinator's order).
std::vector<uint8_t> encode_keyed(uint64_t key, const std::vector<uint8_t>& body);
uint64_t decode_key(const std::vector<uint8_t>& bytes, std::vector<uint8_t>& body);

}  // namespace oops
