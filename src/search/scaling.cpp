#include "search/scaling.hpp"

#include <algorithm>
#include <cstdint>
#include <deque>
#include <queue>

#include "core/types.hpp"
#include "search/split.hpp"

namespace oops {

namespace {

enum class Kind : uint8_t {
  ATTEMPT,  // the coordinator has done its work up to job `job` and hands it out if it may
  ARRIVE,   // job `job` reaches rank `rank`
  FINISH,   // worker `worker` of rank `rank` ends job `job`
  RESULT,   // job `job`'s result from rank `rank` reaches rank 0
  WANT,     // rank 0's ask for a job back (threads wait elsewhere) reaches rank `rank`
  BACK,     // job `job`, given back unrun by rank `rank`, reaches rank 0
  DRY,      // rank `rank`'s word that a thread of it waits with no job there reaches rank 0
};

struct Event {
  double time;
  uint64_t seq;  // ties in the order they were made: the replay is deterministic
  Kind kind;
  int rank, worker;
  size_t job;
  bool operator>(const Event& o) const { return time != o.time ? time > o.time : seq > o.seq; }
};

class Replay {
 public:
  Replay(const ReplayPhase& p, const ReplayCluster& c)
      : p_(p),
        c_(c),
        inbox_(static_cast<size_t>(c.ranks)),
        loads_(std::vector<int>(static_cast<size_t>(c.ranks - 1), c.threads)),
        idle_(static_cast<size_t>(c.ranks)),
        asked_(static_cast<size_t>(c.ranks), false),
        dry_said_(static_cast<size_t>(c.ranks), true),
        busy_(static_cast<size_t>(c.ranks * c.threads), 0.0) {
    for (int r = 0; r < c.ranks; ++r)
      for (int w = c.threads - 1; w >= 0; --w) idle_[static_cast<size_t>(r)].push_back(w);
  }

  ReplayOutcome run() {
    const size_t n = p_.jobs.size();
    solved_ = p_.solved_job < n;
    needed_ = solved_ ? p_.solved_job + 1 : n;
    ReplayOutcome o;
    o.jobs = needed_;
    o.coordinator = solved_ ? p_.jobs[p_.solved_job].release : p_.coordinator;
    o.sequential = o.coordinator;
    for (size_t i = 0; i < needed_; ++i) {
      o.sequential += p_.jobs[i].cost;
      o.largest_job = std::max(o.largest_job, p_.jobs[i].cost);
    }
    if (n > 0)
      schedule(p_.jobs[0].release, Kind::ATTEMPT, 0, 0, 0);
    else
      coordinator_end_ = p_.coordinator;
    while (!events_.empty() && !(reported_ == needed_ && (solved_ || coordinator_end_ >= 0))) {
      const Event e = events_.top();
      events_.pop();
      now_ = e.time;
      handle(e);
      dispatch();
    }
    o.makespan = std::max(end_, solved_ ? 0.0 : coordinator_end_);
    o.given_back = given_back_;
    const double workers = static_cast<double>(busy_.size());
    o.speedup = o.makespan > 0 ? o.sequential / o.makespan : workers;
    o.efficiency = o.speedup / workers;
    double sum = 0, most = 0;
    for (double b : busy_) sum += b, most = std::max(most, b);
    o.balance = most > 0 ? sum / workers / most : 1;
    return o;
  }

 private:
  void schedule(double t, Kind k, int rank, int worker, size_t job) {
    events_.push({t, seq_++, k, rank, worker, job});
  }

  void handle(const Event& e) {
    switch (e.kind) {
      case Kind::ATTEMPT:
        if (queue_.size() >= kJobsAhead) {
          stalled_ = true;  // dispatch() hands it out once a job is taken
        } else {
          hand_out();
        }
        break;
      case Kind::ARRIVE:
        inbox_[static_cast<size_t>(e.rank)].push_back(e.job);
        dry_said_[static_cast<size_t>(e.rank)] = false;
        break;
      case Kind::FINISH:
        idle_[static_cast<size_t>(e.rank)].push_back(e.worker);
        if (e.rank == 0) {
          reported(e.job);
          break;
        }
        schedule(now_ + c_.latency, Kind::RESULT, e.rank, 0, e.job);
        if (inbox_[static_cast<size_t>(e.rank)].empty() &&
            !dry_said_[static_cast<size_t>(e.rank)]) {
          schedule(now_ + c_.latency, Kind::DRY, e.rank, 0, 0);  // the worker stays idle
          dry_said_[static_cast<size_t>(e.rank)] = true;
        }
        break;
      case Kind::DRY:
        loads_.ran_dry(e.rank);
        break;
      case Kind::RESULT:
        returned(e.rank);
        reported(e.job);
        break;
      case Kind::WANT: {
        // the last job the rank holds unstarted goes back; with none, a running job would give
        // a part, which the replay does not have (the ask stays spent until the rank has none)
        auto& inbox = inbox_[static_cast<size_t>(e.rank)];
        if (inbox.empty()) break;
        schedule(now_ + c_.latency, Kind::BACK, e.rank, 0, inbox.back());
        inbox.pop_back();
        break;
      }
      case Kind::BACK:
        returned(e.rank);
        asked_[static_cast<size_t>(e.rank)] = false;
        queue_.insert(std::lower_bound(queue_.begin(), queue_.end(), e.job), e.job);
        ++given_back_;
        break;
    }
  }

  void returned(int rank) {
    loads_.returned(rank);
    if (loads_.in_flight(rank) == 0) asked_[static_cast<size_t>(rank)] = false;
  }

  // The sender's asks (MpiBackend::ask_for_parts): while threads wait and nothing is queued, a
  // rank that runs jobs is asked, in turn, at most once at a time, one ask per waiting thread.
  void ask_for_jobs_back() {
    if (!queue_.empty() || c_.ranks < 2) return;
    const size_t waiting = loads_.idle_threads() + idle_[0].size();
    size_t outstanding = 0;
    for (bool a : asked_) outstanding += a ? 1 : 0;
    const int n = c_.ranks;
    for (int tried = 0; tried < n && outstanding < waiting;
         ++tried, ask_next_ = (ask_next_ + 1) % n) {
      const int r = ask_next_;
      if (r == 0 || asked_[static_cast<size_t>(r)] || loads_.in_flight(r) == 0) continue;
      schedule(now_ + c_.latency, Kind::WANT, r, 0, 0);
      asked_[static_cast<size_t>(r)] = true;
      ++outstanding;
    }
  }

  void hand_out() {
    stalled_ = false;
    const size_t k = next_++;
    queue_.push_back(k);
    if (next_ < p_.jobs.size())
      schedule(now_ + (p_.jobs[next_].release - p_.jobs[k].release), Kind::ATTEMPT, 0, 0, next_);
    else
      coordinator_end_ = now_ + std::max(0.0, p_.coordinator - p_.jobs[k].release);
  }

  void reported(size_t job) {
    if (job >= needed_) return;  // cut by the solution: it cannot matter
    ++reported_;
    end_ = std::max(end_, now_);
  }

  // Rank 0's idle workers take jobs; the sender gives the next ones to the least loaded ranks with
  // room; each rank's idle workers start the jobs it holds; the coordinator goes on once the queue
  // has room.
  void dispatch() {
    for (;;) {
      bool moved = false;
      auto& idle0 = idle_[0];
      while (!idle0.empty() && !queue_.empty()) {
        start(0, idle0.back(), queue_.front());
        idle0.pop_back();
        queue_.pop_front();
        moved = true;
      }
      for (int r = loads_.pick(); r != 0 && !queue_.empty(); r = loads_.pick()) {
        loads_.sent(r);
        asked_[static_cast<size_t>(r)] = false;
        schedule(now_ + c_.latency, Kind::ARRIVE, r, 0, queue_.front());
        queue_.pop_front();
        moved = true;
      }
      for (size_t r = 1; r < inbox_.size(); ++r)
        while (!idle_[r].empty() && !inbox_[r].empty()) {
          start(static_cast<int>(r), idle_[r].back(), inbox_[r].front());
          idle_[r].pop_back();
          inbox_[r].pop_front();
        }
      if (stalled_ && queue_.size() < kJobsAhead) {
        hand_out();
        moved = true;
      }
      if (!moved) break;
    }
    ask_for_jobs_back();
  }

  void start(int rank, int worker, size_t job) {
    const double cost = p_.jobs[job].cost;
    if (job < needed_) busy_[static_cast<size_t>(rank * c_.threads + worker)] += cost;
    schedule(now_ + cost, Kind::FINISH, rank, worker, job);
  }

  const ReplayPhase& p_;
  const ReplayCluster& c_;
  std::priority_queue<Event, std::vector<Event>, std::greater<>> events_;
  uint64_t seq_ = 0;
  double now_ = 0;
  std::deque<size_t> queue_;               // handed out, not taken yet
  std::vector<std::deque<size_t>> inbox_;  // per rank > 0: arrived, not started
  RankLoads loads_;                        // ranks > 0: their jobs sent, results not back
  std::vector<std::vector<int>> idle_;     // per rank: its idle workers
  std::vector<bool> asked_;                // per rank: asked for a job back, not answered yet
  std::vector<bool> dry_said_;             // per rank: said DRY since a job last arrived
  int ask_next_ = 1;                       // the rank asked next
  size_t given_back_ = 0;
  std::vector<double> busy_;  // per worker: the needed jobs' costs it ran
  size_t next_ = 0;           // the next job the coordinator hands out
  bool stalled_ = false;
  bool solved_ = false;
  size_t needed_ = 0, reported_ = 0;
  double end_ = 0;
  double coordinator_end_ = -1;  // when the coordinator has done all its work (-1: not yet)
};

}  // namespace

ReplayOutcome replay(const ReplayPhase& phase, const ReplayCluster& cluster) {
  if (cluster.ranks < 1 || cluster.threads < 1)
    throw Error("replay: a cluster needs at least one rank and one thread per rank");
  if (!(cluster.latency >= 0)) throw Error("replay: a latency must not be negative");
  for (size_t i = 0; i < phase.jobs.size(); ++i)
    if (!(phase.jobs[i].cost >= 0) || !(phase.jobs[i].release >= 0) ||
        (i > 0 && phase.jobs[i].release < phase.jobs[i - 1].release))
      throw Error("replay: job " + std::to_string(i) +
                  " has a negative cost, or a release before the previous job's");
  return Replay(phase, cluster).run();
}

}  // namespace oops
