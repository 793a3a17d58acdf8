// The pieces of a split phase as bytes (src/search/wire.hpp): every field survives the trip
// exactly, garbled bytes are an Error, and a phase whose setup, jobs and results all travel as
// bytes (as between MPI ranks, docs/cluster.md) ends exactly as the sequential search.
#include "search/wire.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "domains/registry.hpp"
#include "search/split.hpp"
#include "split_rig.hpp"

namespace oops {
namespace {

SearchStats some_stats(uint64_t k) {
  return {k, 2 * k + 1, (uint64_t{1} << 63) + k, (Time{1} << 62) + static_cast<Time>(k)};
}

TEST(Wire, PhaseSetupRoundTrip) {
  PhaseSetup s;
  s.frozen.code = {5, 7, 123, 2147483647};
  s.frozen.a_last = 3;
  s.frozen.discovered = {{1, 2}, {3, 4}};
  s.running_start = 4;
  s.tasks = {{0, 1}, {1, (int64_t{1} << 40) + 3}};
  s.T = Time{1} << 50;
  s.root = 4;
  s.ring = {0, 1};
  s.first = 1;
  s.P = 0.5 * 0.1234567890123456789 / 3;  // not exact in decimal: it must come back bit for bit
  s.continue_root = false;
  const PhaseSetup d = decode_setup(encode(s));
  EXPECT_EQ(d.frozen, s.frozen);
  EXPECT_EQ(d.running_start, s.running_start);
  ASSERT_EQ(d.tasks.size(), 2u);
  EXPECT_EQ(d.tasks[1].family, 1u);
  EXPECT_EQ(d.tasks[1].instance, s.tasks[1].instance);
  EXPECT_EQ(d.T, s.T);
  EXPECT_EQ(d.root, s.root);
  EXPECT_EQ(d.ring, s.ring);
  EXPECT_EQ(d.first, s.first);
  EXPECT_EQ(d.P, s.P);
  EXPECT_EQ(d.continue_root, s.continue_root);
}

TEST(Wire, JobAndResultRoundTrip) {
  const Job j{{4, 5, 6}, {7, 9, 11}, 13, (uint64_t{1} << 40) + 3, some_stats(17)};
  const std::vector<uint8_t> keyed = encode_keyed(123456789012345ull, encode(j));
  std::vector<uint8_t> body;
  EXPECT_EQ(decode_key(keyed, body), 123456789012345ull);
  const Job d = decode_job(body);
  EXPECT_EQ(d.path, j.path);
  EXPECT_EQ(d.batch, j.batch);
  EXPECT_EQ(d.after, j.after);
  EXPECT_EQ(d.end, j.end);
  EXPECT_EQ(d.before, j.before);

  JobResult r;
  r.finished = true;
  r.solved = true;
  r.stats = some_stats(3);
  r.solution = {8, 9};
  r.results = {nlohmann::json(), nlohmann::json{{"reached_m", 0.1 + 0.2}, {"moves", 7}}};
  r.wall_s = 1.0 / 3;
  const JobResult e = decode_result(encode(r));
  EXPECT_EQ(e.wall_s, r.wall_s);
  EXPECT_TRUE(e.finished);
  EXPECT_TRUE(e.solved);
  EXPECT_EQ(e.stats, r.stats);
  EXPECT_EQ(e.solution, r.solution);
  EXPECT_EQ(e.results, r.results);
}

TEST(Wire, GarbledBytesAreAnError) {
  const std::vector<uint8_t> job = encode(Job{{1}, {2}, 0, 0, {}});
  EXPECT_THROW(decode_setup(job), Error);  // a job is no setup
  EXPECT_THROW(decode_job({0xff, 0x00, 0x13}), Error);
  EXPECT_THROW(decode_result(std::vector<uint8_t>(job.begin(), job.begin() + 3)), Error);
  std::vector<uint8_t> body;
  EXPECT_THROW(decode_key({1, 2, 3}, body), Error);
}

// search_split with executors that see the phase only as bytes, as a rank > 0 does: each adopts
// the decoded setup and runs decoded jobs, and its results are decoded before the merge.
TEST(Wire, APhaseThroughBytesEndsAsTheSequentialSearch) {
  const Experiment x = load_experiment("symmetry");
  for (int phase = 6; phase <= 13; ++phase) {
    test::SplitHalf half(x, {0}, phase);
    Try& coord = half.coord;
    const HalfPhase& h = half.h;
    const bool solved = half.solved;
    JobQueue q(coord.setup(h));
    Try remote_a(x), remote_b(x);
    SplitCounts counts;
    test::NeverStop monitor;
    const SearchStats before = coord.stats();
    SplitPhaseLog log;
    int logs = 0;
    const bool split_solved = search_split(
        coord, h, monitor, h.P / 64, q,
        [&](JobQueue& jobs) {
          std::vector<std::thread> ts;
          for (Try* w : {&remote_a, &remote_b})
            ts.emplace_back([w, &jobs] {
              const PhaseSetup setup = decode_setup(encode(jobs.setup()));
              w->adopt(setup);
              JobQueue::Taken t;
              while (jobs.take(t)) {
                const Job job = decode_job(encode(*t.job));
                jobs.deliver(t.index, decode_result(encode(run_job(*w, setup, job))));
              }
            });
          return test::as_executors(std::move(ts));
        },
        counts,
        [&](const SplitPhaseLog& l) {
          log = l;
          ++logs;
        });
    half.expect_same(split_solved, "phase " + std::to_string(phase));
    // the job log accounts for every unit the sequential search counts: the coordinator's own up
    // to the solving job's release, and the jobs up to it (all of them without one)
    ASSERT_EQ(logs, 1);
    EXPECT_EQ(log.jobs.size(), counts.jobs_handed_out);
    EXPECT_EQ(log.solved, solved);
    EXPECT_EQ(log.T, Time{1} << phase);
    const size_t last = log.solved_job == kNoJob ? log.jobs.size() : log.solved_job + 1;
    Time units = log.solved_job == kNoJob ? log.coordinator.time_units
                                          : log.jobs[log.solved_job].released_units;
    for (size_t i = 0; i < last; ++i) {
      EXPECT_TRUE(log.jobs[i].finished);
      EXPECT_LE(log.jobs[i].released_units, log.coordinator.time_units);
      if (i > 0) {
        EXPECT_GE(log.jobs[i].released_units, log.jobs[i - 1].released_units);
      }
      units += log.jobs[i].units;
    }
    EXPECT_EQ(units, (coord.stats() - before).time_units) << "phase " << phase;
    EXPECT_GT(counts.jobs_handed_out, 0u) << "phase " << phase;
  }
}

}  // namespace
}  // namespace oops
