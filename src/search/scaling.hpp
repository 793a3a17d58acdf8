// A split half phase replayed on simulated ranks (docs/cluster.md, "Scaling"): the jobs' recorded
// costs (job.hpp's SplitPhaseLog) scheduled by the MPI backend's rule (rank_loads.hpp, mpi.cpp), to
// see how a phase would scale on N ranks without having them. Pure: the same input gives the same
// figures on any machine.
//
// The rule, as the backend has it: the coordinator (a thread of its own on rank 0) hands the jobs
// out in the sequential order, each once it has done its own work up to that job's release, and
// waits while kJobsAhead of them are untaken; rank 0's worker threads take jobs from that queue;
// the sender gives each next job to the least loaded rank > 0 that holds fewer than its threads +
// its lead (RankLoads, rank_loads.hpp: kJobsAheadPerRank at first, doubled each time the rank says
// that a thread of it waits with no job there); a rank runs its jobs in the order they came, and a
// job costs a message there and one back (`latency` each way). While threads wait and rank 0 has no
// job queued, the sender asks the ranks that run jobs, in turn, for one back: a rank gives back
// the last job it holds unstarted, if any, and rank 0 queues it again (a message each way). The
// parts that running jobs give are not replayed (a rank asked with no job unstarted gives none
// back, and is not asked again until it has a job again). When a job solves the half, the phase
// ends once that job and every job before it have reported; without a solution, once every job
// has and the coordinator has done all its own work.
#pragma once

#include <cstddef>
#include <vector>

namespace oops {

// One job, in one cost measure (time units, or wall seconds).
struct ReplayJob {
  double cost = 0;
  double release = 0;  // the coordinator's own work before it handed this job out
};

struct ReplayPhase {
  std::vector<ReplayJob> jobs;                  // in the sequential order
  double coordinator = 0;                       // the coordinator's own work, all of it
  size_t solved_job = static_cast<size_t>(-1);  // the job that solved the half (-1: none)
};

struct ReplayCluster {
  int ranks = 1;
  int threads = 1;     // worker threads on every rank
  double latency = 0;  // one message, in the cost's measure
};

struct ReplayOutcome {
  double sequential = 0;   // the work of the sequential search (its time on one worker)
  double makespan = 0;     // the split phase's time on the cluster
  double speedup = 0;      // sequential / makespan
  double efficiency = 0;   // speedup per worker thread
  double balance = 0;      // the workers' mean busy time over the busiest one's (1: even)
  size_t jobs = 0;         // the jobs that counted (up to the solution)
  double largest_job = 0;  // the costliest of them
  size_t given_back = 0;   // jobs that ranks gave back unrun (for threads waiting elsewhere)
  double coordinator =
      0;  // the coordinator's own work that counted (up to the solving job's release)
};

ReplayOutcome replay(const ReplayPhase& phase, const ReplayCluster& cluster);

}  // namespace oops
