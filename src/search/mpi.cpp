#include "search/mpi.hpp"

#include <cstdlib>
#include <cstring>

#include "core/hash.hpp"
#include "lang/language.hpp"
#include "search/source_id.hpp"
#include "search/wire.hpp"

#ifdef OOPS_HAVE_MPI
#include <mpi.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <list>
#include <set>
#include <thread>

#include "search/split.hpp"
#endif

namespace oops {

namespace {

// The number of ranks an MPI launcher started (0: none started this process). OpenMPI's mpirun
// sets OMPI_COMM_WORLD_SIZE; MPICH's and Slurm's PMI set PMI_SIZE, PMIx sets PMIX_RANK (then
// MPI_Init tells the size).
int launched_ranks() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* v = std::getenv(var)) return std::atoi(v);
  if (std::getenv("PMIX_RANK")) return -1;  // some; MPI says how many
  return 0;
}

}  // namespace

std::string experiment_id(const Experiment& x) {
  return hex64(fnv1a(x.text)) + (x.search.incremental ? "" : " lsearch");
}

bool Cluster::built_with_mpi() {
#ifdef OOPS_HAVE_MPI
  return true;
#else
  return false;
#endif
}

#ifndef OOPS_HAVE_MPI

Cluster::Cluster() {
  const int n = launched_ranks();
  if (n > 1 || n < 0)
    throw Error(
        "started by an MPI launcher, but this oops was built without MPI (OOPS_MPI=OFF, or no MPI "
        "library found): install libopenmpi-dev and rebuild (docs/cluster.md)");
}
Cluster::~Cluster() = default;
bool Cluster::agree(const std::string&, int, const std::string&) { return true; }
void Cluster::serve(const Experiment&, int) {}
std::unique_ptr<PhaseBackend> Cluster::backend(const Experiment&, int, double, double) {
  return nullptr;
}

#else

namespace {

// What must be the same in every rank's binary for the ranks to search alike beside its sources
// (kSourceId, compared first): the instruction table (names, stack effects, costs), the wire
// format, the byte order and the compiler.
std::string build_id() {
  std::string s = "wire " + std::to_string(kWireVersion) + "\n";
  for (const PrimitiveInfo& p : primitives())
    s += std::string(p.name) + " " + p.group + " " + std::to_string(p.pops) + " " +
         std::to_string(p.pushes) + " " + p.cost + "\n";
  const uint32_t one = 1;
  unsigned char first_byte;
  std::memcpy(&first_byte, &one, 1);
  s += first_byte == 1 ? "little-endian\n" : "big-endian\n";
  s += __VERSION__;
  return hex64(fnv1a(s));
}

MPI_Comm g_comm = MPI_COMM_NULL;  // the run's own communicator (a duplicate of MPI_COMM_WORLD)

// The messages between rank 0 and the others. Within one pair of ranks MPI delivers them in order.
enum Tag : int {
  HELLO = 1,  // rank > 0 -> 0 at startup: its experiment, build and threads (JSON)
  GO,         // 0 -> all: the ranks agree, the run starts
  QUIT,       // 0 -> all: the run ends (payload: why, if it never started)
  SETUP,      // 0 -> all: a split phase begins (its PhaseSetup)
  JOB,        // 0 -> r: a job, keyed by its place in the sequential order
  RESULT,     // r -> 0: a job's result, keyed
  WANT,       // 0 -> r: threads wait elsewhere: give back a job not started (RETURN), or a part
  PART,       // r -> 0: a part given away, keyed (before the result of the job it came from)
  RETURN,     // r -> 0: to WANT, the last job queued there, not started (KEY)
  DRY,        // r -> 0: a thread here waits and no job is queued (once after each job received)
  CUT,        // 0 -> all: job KEY solved the phase; later jobs cannot matter
  STOP,       // 0 -> all: the phase stops (a stop request or a failure)
  PHASE_END,  // 0 -> all: the phase is over; answer with PHASE_DONE
  PHASE_DONE  // r -> 0: the last message of r in the phase
};

void check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, text, &len);
  throw Error(std::string("cluster: ") + what + ": " + std::string(text, static_cast<size_t>(len)));
}

struct Message {
  int source = 0, tag = 0;
  std::vector<uint8_t> bytes;
};

// A message from `source` (MPI_ANY_SOURCE: any rank), if one has come.
bool try_receive(int source, Message& m) {
  int flag = 0;
  MPI_Status st;
  check(MPI_Iprobe(source, MPI_ANY_TAG, g_comm, &flag, &st), "probe");
  if (!flag) return false;
  int count = 0;
  check(MPI_Get_count(&st, MPI_BYTE, &count), "message size");
  m.source = st.MPI_SOURCE;
  m.tag = st.MPI_TAG;
  m.bytes.resize(static_cast<size_t>(count));
  check(MPI_Recv(m.bytes.data(), count, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, g_comm,
                 MPI_STATUS_IGNORE),
        "receive");
  return true;
}

// Sleeps between polls that found nothing, longer the longer nothing comes: MPI's blocking calls
// would spin and take a core from the search.
class Backoff {
 public:
  explicit Backoff(std::chrono::microseconds longest) : longest_(longest) {}
  void reset() { wait_ = kShortest; }
  std::chrono::microseconds next() {
    const auto w = wait_;
    wait_ = std::min(longest_, wait_ * 2);
    return w;
  }
  void sleep() { std::this_thread::sleep_for(next()); }

 private:
  static constexpr std::chrono::microseconds kShortest{100};
  std::chrono::microseconds longest_, wait_ = kShortest;
};

// A blocking receive from `source` that sleeps while nothing comes.
Message receive(int source) {
  Message m;
  Backoff b(std::chrono::milliseconds(5));
  while (!try_receive(source, m)) b.sleep();
  return m;
}

// Sends without blocking (two ranks that both sent a large message before receiving would wait
// for each other); each buffer is kept until its send completes.
class Outbox {
 public:
  void send(int rank, int tag, std::vector<uint8_t> bytes) {
    pending_.emplace_back();
    Pending& p = pending_.back();
    p.bytes = std::move(bytes);
    check(MPI_Isend(p.bytes.data(), static_cast<int>(p.bytes.size()), MPI_BYTE, rank, tag, g_comm,
                    &p.request),
          "send");
    progress();
  }
  void progress() {
    for (auto it = pending_.begin(); it != pending_.end();) {
      int done = 0;
      check(MPI_Test(&it->request, &done, MPI_STATUS_IGNORE), "send");
      it = done ? pending_.erase(it) : std::next(it);
    }
  }
  void wait_all() {
    Backoff b(std::chrono::milliseconds(1));
    while (!pending_.empty()) {
      progress();
      if (!pending_.empty()) b.sleep();
    }
  }

 private:
  struct Pending {
    MPI_Request request = MPI_REQUEST_NULL;
    std::vector<uint8_t> bytes;
  };
  std::list<Pending> pending_;
};

std::vector<uint8_t> bytes_of(const std::string& s) { return {s.begin(), s.end()}; }
std::string text_of(const std::vector<uint8_t>& b) { return {b.begin(), b.end()}; }
std::vector<uint8_t> key_bytes(uint64_t key) { return encode_keyed(key, {}); }

// The longest sleep between polls during a split phase. The poller shares a core with the
// workers, and polling every 20-200 µs cost them 10-15 % on two ranks of one core each
// (docs/cluster.md, "Speed"); the leads, which grow where a rank runs dry, cover the wait.
constexpr std::chrono::microseconds kLongestPhasePoll{1000};

// Rank 0's backend: search_split with its own workers and a sender to the other ranks.
class MpiBackend final : public PhaseBackend {
 public:
  MpiBackend(Cluster& c, const Experiment& x, const std::vector<int>& threads,
             double split_fraction, double min_budget)
      : cluster_(c),
        split_fraction_(split_fraction),
        min_budget_(min_budget),
        local_(x, std::max(1, threads[0])),
        remote_threads_(threads.begin() + 1, threads.end()) {}

  bool search(Try& root, const HalfPhase& h, TryMonitor& monitor) override {
    if (h.P * static_cast<double>(root.T()) < min_budget_ || !cluster_.broken().empty())
      return root.search(h.root, h.ring, h.first, 0, h.P);  // not worth the ranks
    JobQueue q(root.setup(h));
    return search_split(
        root, h, monitor, h.P * split_fraction_, q,
        [this](JobQueue& jobs) {
          const Executors local = local_.start(jobs);
          auto sender = std::make_shared<std::thread>([this, &jobs] { send_to_ranks(jobs); });
          return Executors{local.count + 1, [local, sender] {
                             local.join();
                             sender->join();
                           }};
        },
        counts_, job_log_);
  }
  void reset() override { local_.reset(); }
  uint64_t jobs_handed_out() const override { return counts_.jobs_handed_out; }
  uint64_t solutions_from_jobs() const override { return counts_.solutions_from_jobs; }
  uint64_t parts_given() const override { return counts_.parts_given; }
  uint64_t jobs_sent_away() const override { return sent_away_; }
  uint64_t parts_from_away() const override { return parts_received_; }
  uint64_t jobs_given_back() const override { return jobs_given_back_; }

 private:
  // The sender (the only thread that calls MPI during a split phase): the setup to every rank,
  // then jobs to whichever rank has room, in the queue's order, and their results into the
  // queue; a cut or a stop to every rank when one happens. Jobs in flight that can no longer
  // matter are delivered as cancelled at once and their late results dropped; the phase ends with
  // PHASE_END, answered by each rank's PHASE_DONE after its last result.
  void send_to_ranks(JobQueue& q) {
    const int n = cluster_.size();
    Outbox out;
    try {
      const std::vector<uint8_t> setup = encode(q.setup());
      for (int r = 1; r < n; ++r) out.send(r, SETUP, setup);
      struct InFlight {
        size_t index, key;
      };
      std::vector<std::vector<InFlight> > in_flight(static_cast<size_t>(n));
      // each rank holds jobs beyond its threads, so that a thread that ends one finds the next
      // without waiting for a message (small jobs take microseconds, a message tens of them)
      RankLoads loads(remote_threads_);
      std::set<size_t> dropped;  // keys delivered as cancelled: a late result is dropped
      // the ranks asked for a part (WANT) that have not given one yet, and who is asked next
      std::vector<bool> asked(static_cast<size_t>(n), false);
      int ask_next = 1;
      size_t cut_sent = kNoJob;
      bool stop_sent = false;
      Backoff idle(kLongestPhasePoll);
      auto returned = [&](int r) {
        loads.returned(r);
        if (in_flight[static_cast<size_t>(r)].empty())
          asked[static_cast<size_t>(r)] = false;  // nothing runs there to give a part
      };
      auto drop_if = [&](auto&& pred) {
        for (int r = 1; r < n; ++r) {
          auto& jobs = in_flight[static_cast<size_t>(r)];
          for (auto it = jobs.begin(); it != jobs.end();) {
            if (!pred(it->key)) {
              ++it;
              continue;
            }
            dropped.insert(it->key);
            q.deliver(it->index, {});
            it = jobs.erase(it);
            returned(r);
          }
        }
      };
      for (;;) {
        bool busy = false;
        Message m;
        while (try_receive(MPI_ANY_SOURCE, m)) {
          busy = true;
          std::vector<uint8_t> body;
          if (m.tag == DRY) {
            loads.ran_dry(m.source);  // its jobs are shorter than the trip of a message
            continue;
          }
          if (m.tag == PART) {
            // its key lies within the range of a job the rank runs (the merge orders by keys)
            const size_t key = decode_key(m.bytes, body);
            asked[static_cast<size_t>(m.source)] = false;
            q.push_part(decode_job(body), key);
            ++parts_received_;
            continue;
          }
          if (m.tag != RESULT && m.tag != RETURN)
            throw Error("cluster: an unexpected message from rank " + std::to_string(m.source));
          const size_t key = decode_key(m.bytes, body);  // a RETURN has no body
          auto& jobs = in_flight[static_cast<size_t>(m.source)];
          const auto it = std::find_if(jobs.begin(), jobs.end(),
                                       [&](const InFlight& f) { return f.key == key; });
          if (it != jobs.end()) {
            const size_t index = it->index;
            jobs.erase(it);
            returned(m.source);
            if (m.tag == RESULT) {
              q.deliver(index, decode_result(body));
            } else {
              asked[static_cast<size_t>(m.source)] = false;
              q.untake(index);  // the next rank with room gets it
              ++jobs_given_back_;
            }
          } else if (!dropped.count(key)) {
            throw Error("cluster: rank " + std::to_string(m.source) + " sent " +
                        (m.tag == RESULT ? "the result of" : "back") + " a job it was not given");
          }
        }
        if (q.stopping() && !stop_sent) {
          for (int r = 1; r < n; ++r) out.send(r, STOP, {});
          stop_sent = true;
          drop_if([](size_t) { return true; });
        }
        const size_t solved = q.first_solved();
        if (solved != kNoJob && solved != cut_sent) {
          for (int r = 1; r < n; ++r) out.send(r, CUT, key_bytes(solved));
          cut_sent = solved;
          drop_if([&](size_t index) { return !job_needed(index, solved); });
        }
        bool room = false;
        for (int r = loads.pick(); r != 0 && !stop_sent; r = loads.pick()) {
          JobQueue::Taken t;
          if (!q.try_take(t)) {
            room = true;
            break;
          }
          busy = true;
          if (q.cancelled(t.key)) {
            q.deliver(t.index, {});
            continue;
          }
          out.send(r, JOB, encode_keyed(t.key, encode(*t.job)));
          in_flight[static_cast<size_t>(r)].push_back({t.index, t.key});
          asked[static_cast<size_t>(r)] = false;  // a job ends the rank's requests (JobQueue::push)
          loads.sent(r);
          if (++sent_away_ % 4 == 0 && stress_parts()) {
            out.send(r, WANT, {});  // a job back, or a part
            asked[static_cast<size_t>(r)] = true;
          }
        }
        if (!stop_sent) ask_for_parts(q, out, loads, in_flight, asked, ask_next);
        out.progress();
        bool none_in_flight = true;
        for (const auto& jobs : in_flight) none_in_flight = none_in_flight && jobs.empty();
        if (q.drained() && none_in_flight) break;
        if (busy) {
          idle.reset();
        } else if (room && !q.drained()) {
          q.wait_for_work(idle.next());  // a new job wakes it at once
        } else {
          idle.sleep();
        }
      }
      for (int r = 1; r < n; ++r) out.send(r, PHASE_END, {});
      for (int done = 1; done < n;) {
        const Message m = receive(MPI_ANY_SOURCE);
        if (m.tag == PHASE_DONE) ++done;  // results before it are late ones, dropped
      }
      out.wait_all();
    } catch (const std::exception& e) {
      // the ranks no longer follow the protocol: the run stops, its last checkpoint kept
      cluster_.set_broken(e.what());
      q.fail(e.what());
    }
  }

  // Threads wait for work on some rank (rank 0's own workers included) and no job is queued: asks
  // running jobs for parts, one ask per idle thread at most, each of a rank (or rank 0's own
  // workers) not asked yet, in turn.
  template <class InFlightLists>
  void ask_for_parts(JobQueue& q, Outbox& out, const RankLoads& loads,
                     const InFlightLists& in_flight, std::vector<bool>& asked, int& next) {
    const int n = cluster_.size();
    const size_t idle = loads.idle_threads() + q.idle();
    if (idle == 0 || q.untaken() > 0) return;
    const size_t local_busy =
        static_cast<size_t>(local_.size()) - std::min(static_cast<size_t>(local_.size()), q.idle());
    if (local_busy == 0) q.clear_requests();  // none of rank 0's workers runs a job to give
    asked[0] = q.requests() > 0;
    size_t outstanding = 0;
    for (bool a : asked) outstanding += a ? 1 : 0;
    for (int tried = 0; tried < n && outstanding < idle; ++tried, next = (next + 1) % n) {
      const size_t r = static_cast<size_t>(next);
      if (asked[r]) continue;
      if (r == 0) {
        if (local_busy == 0) continue;
        q.request_part();
      } else {
        if (in_flight[r].empty()) continue;
        out.send(next, WANT, {});
      }
      asked[r] = true;
      ++outstanding;
    }
  }

  Cluster& cluster_;
  double split_fraction_, min_budget_;
  WorkerPool local_;
  std::vector<int> remote_threads_;  // the worker threads of ranks 1, 2, ...
  SplitCounts counts_;
  std::atomic<uint64_t> sent_away_{0}, parts_received_{0}, jobs_given_back_{0};
};

}  // namespace

Cluster::Cluster() {
  const int n = launched_ranks();
  if (n == 0 || n == 1) return;  // no launcher, or one rank: no MPI at all
  int provided = 0;
  check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided), "MPI_Init");
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  check(MPI_Comm_dup(MPI_COMM_WORLD, &g_comm), "communicator");
  MPI_Comm_set_errhandler(g_comm, MPI_ERRORS_RETURN);
  MPI_Comm_rank(g_comm, &rank_);
  MPI_Comm_size(g_comm, &size_);
  threads_.assign(static_cast<size_t>(size_), 1);
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    throw Error(
        "cluster: this MPI library does not let a second thread call it (MPI_THREAD_SERIALIZED)");
  }
}

Cluster::~Cluster() {
  if (g_comm == MPI_COMM_NULL) return;
  if (!broken_.empty()) {
    // a rank died or the protocol failed: nothing can be finished in order
    std::fprintf(stderr, "oops: rank %d: %s: ending every rank\n", rank_, broken_.c_str());
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  try {
    if (rank_ == 0) {
      if (!agreed_)  // every rank sends its HELLO first, whatever happened here
        for (int r = 1; r < size_; ++r) receive(r);
      if (!ended_) {
        Outbox out;
        for (int r = 1; r < size_; ++r) out.send(r, QUIT, {});
        out.wait_all();
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "oops: rank %d: %s\n", rank_, e.what());
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  MPI_Comm_free(&g_comm);
  MPI_Finalize();
}

bool Cluster::agree(const std::string& experiment, int threads, const std::string& load_error) {
  if (!several()) return true;
  const nlohmann::json hello = {{"experiment", experiment},
                                {"build", build_id()},
                                {"sources", kSourceId},
                                {"threads", threads},
                                {"error", load_error}};
  if (rank_ > 0) {
    Outbox out;
    out.send(0, HELLO, bytes_of(hello.dump()));
    const Message m = receive(0);
    out.wait_all();
    return m.tag == GO;
  }
  std::string differs;
  threads_[0] = threads;
  for (int r = 1; r < size_; ++r) {
    const nlohmann::json h = nlohmann::json::parse(text_of(receive(r).bytes), nullptr, false);
    const std::string who = "rank " + std::to_string(r) + " of " + std::to_string(size_);
    std::string why;
    if (!h.is_object() || !h.contains("build"))
      why = who + " sent no greeting one understands";
    else if (!h["error"].get<std::string>().empty())
      why = who + ": " + h["error"].get<std::string>();
    else if (h.value("sources", std::string()) != kSourceId)
      why = who + " runs oops built from other sources (source id " +
            h.value("sources", std::string("none")).substr(0, 12) + ", rank 0's " +
            std::string(kSourceId).substr(0, 12) + ")";
    else if (h["build"] != build_id())
      why = who + " runs another build of oops (its instruction table or compiler differs)";
    else if (h["experiment"] != experiment)
      why = who + " loaded another experiment (its text differs from rank 0's)";
    else
      threads_[static_cast<size_t>(r)] = h["threads"].get<int>();
    if (differs.empty()) differs = why;
  }
  agreed_ = true;
  Outbox out;
  for (int r = 1; r < size_; ++r) out.send(r, differs.empty() ? GO : QUIT, bytes_of(differs));
  out.wait_all();
  if (!differs.empty()) {
    ended_ = true;
    throw Error("cluster: " + differs +
                " (every rank must run the same oops on the same experiment: "
                "docs/cluster.md)");
  }
  return true;
}

void Cluster::serve(const Experiment& x, int threads) {
  WorkerPool pool(x, std::max(1, threads));
  Outbox out;
  for (;;) {
    Message m = receive(0);
    if (m.tag == QUIT) break;
    if (m.tag != SETUP) throw Error("cluster: an unexpected message from rank 0");
    JobQueue q(decode_setup(m.bytes), true);
    const Executors workers = pool.start(q);
    Backoff idle(kLongestPhasePoll);
    bool dry_said = true;  // whether DRY was sent since the last job came (none yet)
    try {
      for (bool phase_over = false; !phase_over;) {
        bool busy = false;
        while (!phase_over && try_receive(0, m)) {
          busy = true;
          std::vector<uint8_t> body;
          switch (m.tag) {
            case JOB: {
              const uint64_t key = decode_key(m.bytes, body);
              q.push(decode_job(body), key);
              dry_said = false;
              break;
            }
            case CUT:
              q.solved_at(decode_key(m.bytes, body));
              break;
            case WANT: {
              // threads wait elsewhere: a job queued here goes back before a part is given
              size_t key = 0;
              if (q.give_back_last(key))
                out.send(0, RETURN, key_bytes(key));
              else
                q.request_part();
              break;
            }
            case STOP:
              q.stop();
              break;
            case PHASE_END:
              phase_over = true;
              break;
            default:
              throw Error("cluster: an unexpected message from rank 0");
          }
        }
        // a job that failed here fails the run (rank 0 cannot merge without its result)
        if (q.out_of_memory()) throw Error("out of memory");
        if (!q.error().empty()) throw Error(q.error());
        // the parts first: a worker gives one before it delivers its job's result, so every part
        // of a job whose result goes now is in take_parts() (taken after the results)
        const std::vector<size_t> delivered = q.newly_delivered();
        for (auto& [key, part] : q.take_parts()) {
          busy = true;
          out.send(0, PART, encode_keyed(key, encode(part)));
        }
        for (size_t i : delivered) {
          busy = true;
          out.send(0, RESULT, encode_keyed(q.key(i), encode(q.result(i))));
        }
        if (!dry_said && q.untaken() == 0 && q.idle() > 0) {
          out.send(0, DRY, {});  // rank 0 then sends more ahead
          dry_said = true;
        }
        out.progress();
        if (busy)
          idle.reset();
        else
          q.wait_for_delivery(idle.next());  // a result wakes it at once
      }
    } catch (const std::exception& e) {
      q.stop();
      workers.join();
      set_broken(e.what());  // the destructor ends every rank: rank 0 waits for this one
      throw;
    }
    q.stop();  // jobs still queued were cut: they cannot matter
    workers.join();
    out.send(0, PHASE_DONE, {});
  }
  out.wait_all();
}

std::unique_ptr<PhaseBackend> Cluster::backend(const Experiment& x, int threads,
                                               double split_fraction, double min_budget) {
  threads_[0] = threads;
  return std::make_unique<MpiBackend>(*this, x, threads_, split_fraction, min_budget);
}

#endif

}  // namespace oops
