// The incremental driver of the OOPS search (docs/search.md; the paper's Method 4.2): it solves
// the tasks in turn, in phases T = 2^i, giving half of each phase's budget to prolongations of the
// most recent program and half to fresh programs, freezing each solution. One half phase's Try
// (try.hpp) is run by a phase backend (backend.hpp): in this thread, or split over threads.
// Everything here is a deterministic function of the experiment: time is virtual.
#pragma once

#include <atomic>
#include <chrono>
#include <csignal>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <vector>

#include "experiment/experiment.hpp"
#include "machine/model.hpp"
#include "search/backend.hpp"
#include "search/root_ahead.hpp"
#include "search/stats.hpp"
#include "search/try.hpp"

namespace oops {

// A record with a field list (SearchStats, Work) in JSON: put_fields writes each field into the
// object j beside what it holds (a task's entry in summary.json holds its counters so), and
// get_fields reads them back (nlohmann's exception for a missing or mistyped one, an Error for an
// integer out of its field's range).
template <class R>
void put_fields(nlohmann::json& j, const R& r) {
  R::fields([&](const char* name, const auto& v) { j[name] = v; }, r);
}
// An integer of a run file, read exactly: get<T>() casts whatever number it finds (a float beyond
// T's range, 1e300, is undefined behaviour; 4294967297 as a 32-bit token became 1), so anything but
// an integer in T's range is an Error naming the field. Run files may come from another version or
// another person (docs/reliability.md).
template <class T>
T exact_integer(const nlohmann::json& j, const char* field) {
  constexpr T lo = std::numeric_limits<T>::min(), hi = std::numeric_limits<T>::max();
  if (j.is_number_unsigned()) {
    if (j.get<uint64_t>() <= static_cast<uint64_t>(hi)) return static_cast<T>(j.get<uint64_t>());
  } else if (j.is_number_integer()) {
    const int64_t v = j.get<int64_t>();
    if (v >= static_cast<int64_t>(lo) &&
        (v < 0 || static_cast<uint64_t>(v) <= static_cast<uint64_t>(hi)))
      return static_cast<T>(v);
  }
  throw Error(std::string("'") + field + "' is not an integer in " + std::to_string(lo) + ".." +
              std::to_string(hi));
}

template <class R>
void get_fields(const nlohmann::json& j, R& r) {
  R::fields(
      [&](const char* name, auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>)
          v = exact_integer<T>(j.at(name), name);
        else
          v = j.at(name).get<T>();
      },
      r);
}
inline void to_json(nlohmann::json& j, const SearchStats& s) {
  j = nlohmann::json::object();
  put_fields(j, s);
}
inline void from_json(const nlohmann::json& j, SearchStats& s) { get_fields(j, s); }
inline void to_json(nlohmann::json& j, const Work& w) {
  j = nlohmann::json::object();
  put_fields(j, w);
}
inline void from_json(const nlohmann::json& j, Work& w) { get_fields(j, w); }

struct TaskResult {
  size_t index = 0;  // 1-based position in the task sequence
  Task task{};
  std::string name;         // e.g. "hanoi n=3", "examples A000045"
  std::string description;  // the domain's words for the instance (an OEIS name), or ""
  size_t tapes = 1;         // the tapes one program solved (an examples problem: its training ones)
  bool solved = false;
  bool stopped = false;           // the search was asked to stop before the task was solved
  Time T = 0;                     // T of the successful phase (or of the last phase tried)
  std::string search;             // "prolongation" or "fresh"
  Addr start = 0;                 // a_last after the task: where the solving program starts
  std::vector<Token> program;     // the whole solving program, from start to a_frozen
  std::vector<Token> new_tokens;  // the tokens this task added to the code
  SearchStats stats;
  Work work;               // reported only: may differ after a resume, like wall_s
  double wall_s = 0;       // reported only, never used by the search
  nlohmann::json results;  // the domain's results for the task's own tape when it was solved
  // The solving program run on the family's held-out instances (Domain::held_out), each within
  // the solving phase's T: how many it solved. Reported only; the search never sees them.
  size_t held_out_passed = 0, held_out_total = 0;
  // A function's solution run whole on the task's own tapes, as oops exec runs it: how many it
  // fails (only a program that reads its own code can fail any). Reported only.
  size_t whole_failed = 0;
};

// Receives what the search does; all calls come from the searching thread.
class SearchObserver {
 public:
  virtual ~SearchObserver() = default;
  virtual void task_started(const TaskResult& /*r*/) {}
  // `so_far` counts the current task only.
  virtual void phase_finished(const TaskResult& /*r*/, Time /*T*/, const SearchStats& /*so_far*/) {}
  virtual void task_finished(const TaskResult& /*r*/) {}
  // Called now and then during a phase (every few thousand Try calls).
  virtual void progress(const TaskResult& /*r*/, Time /*T*/, const SearchStats& /*so_far*/) {}
};

// Everything a checkpoint needs to continue a search exactly (docs/runs.md): the frozen
// code and program boundaries, the task sequence, the counters, and where the current task's
// search stands (the next phase to run).
struct SearchState {
  FrozenCode frozen;
  std::vector<Task> tasks;
  size_t next = 0;       // index of the task being solved or to solve next
  SearchStats stats;     // all counters so far
  bool in_task = false;  // a task's search has begun: resume at next_phase
  int next_phase = 1;
  SearchStats task_stats;  // the current task's counters so far
  Work task_work;          // the current task's work so far (reported only)
  double task_wall_s = 0;  // the current task's wall time so far (reported only)
};

// The state of a search of `x` before its first task, with the programs `found` frozen after the
// declared code as self-discovered ones (Model::setup_programs): where a test or a bench workload
// (hanoi-ring-34) starts a phase of a later task.
SearchState state_after(const Experiment& x, const std::vector<std::string>& found);

class Cluster;

// Where and how a search's phases run (Searcher::set_parallelism). The split of the search tree
// and the merge make every result and count exactly those of the sequential search.
struct Parallelism {
  // worker threads (1: search in this thread; more: ThreadBackend)
  int threads = 1;
  // > 0: split the phases as on this many worker threads, but run them one at a time in virtual
  // time (VirtualClocks, virtual_clocks.hpp): the job log tells how long each half would take
  int simulated_workers = 0;
  // subtrees below split_fraction of a phase's probability become jobs, and only phases with a
  // budget P*T of at least split_budget are split
  double split_fraction = kDefaultSplitFraction;
  double split_budget = kDefaultSplitBudget;
  // the large phases on every rank of this cluster (MpiBackend, mpi.hpp; docs/cluster.md), this
  // process being its rank 0 with `threads` threads; nullptr or a cluster of one rank: not
  Cluster* cluster = nullptr;
  // with threads > 1: the next task's root run computed ahead on an idle core while the current
  // task's runs (RootAhead, root_ahead.hpp); the results are the same either way
  bool root_ahead = true;
};

class Searcher : private TryMonitor {
 public:
  explicit Searcher(const Experiment& x, SearchObserver* observer = nullptr);
  ~Searcher() override;

  const Experiment& experiment() const { return x_; }
  const Model& model() const { return try_.model(); }
  // tasks solved or given up so far, and in the sequence (tasks, not tapes: experiment.hpp, Task)
  size_t tasks_done() const;
  size_t task_count() const;
  bool finished() const { return next_ >= try_.tasks().size() || failed_; }

  // Solves the next task of the sequence (or gives up at max_phase) and returns its result.
  // If a stop was requested meanwhile, returns early with `stopped` set; the state() taken at the
  // last phase boundary then continues the search exactly.
  TaskResult solve_next();
  // Asks a running search to stop soon (from a signal handler: it only sets a flag).
  void request_stop() { stop_requested_.store(true, std::memory_order_relaxed); }
  bool stopped() const { return try_.stopped(); }

  // The state at the current phase boundary (valid inside SearchObserver calls and between
  // tasks), and the way back into it. restore() requires a Searcher of the same experiment.
  SearchState state() const;
  void restore(const SearchState& st);

  // How the phases are searched (Parallelism): the backend is made from it, once per call. Every
  // result and count is the sequential search's.
  void set_parallelism(const Parallelism& p);
  const Parallelism& parallelism() const { return parallelism_; }
  // Gives what each split half phase cost, job by job, to `log` (docs/cluster.md, "Scaling").
  void set_job_log(JobLog log);
  uint64_t jobs_handed_out() const { return backend_->jobs_handed_out(); }
  uint64_t solutions_from_jobs() const { return backend_->solutions_from_jobs(); }
  uint64_t parts_given() const { return backend_->parts_given(); }
  uint64_t jobs_sent_away() const { return backend_->jobs_sent_away(); }
  uint64_t parts_from_away() const { return backend_->parts_from_away(); }
  uint64_t jobs_given_back() const { return backend_->jobs_given_back(); }

  // One Try over prefixes of code[1..qp] (docs/search.md, "Try") on the tasks `ring` (indices into
  // the experiment's task list), starting with ring[first], from time t with probability P at the
  // phase set_T() set. Public for tests; the tapes must have been initialised.
  bool try_prefix(Addr qp, const std::vector<size_t>& ring, size_t first, Time t, double P) {
    return try_.search(qp, ring, first, t, P);
  }
  // One half of a phase as solve_next() runs it (bench, tests): Try from q[qp] on `ring`, its tapes
  // initialised for a program starting at `start`, with probability P at the phase set_T() set,
  // run by the backend.
  bool search_phase(Addr qp, Addr start, const std::vector<size_t>& ring, size_t first, double P);
  void set_T(Time T) { try_.set_T(T); }
  // Whether a phase's root run of one task continues from where the previous phase's left it
  // (on by default; off for tests that compare).
  void set_continue_root(bool on) { try_.set_continue_root(on); }
  // The instructions and time units counted in stats() but skipped by continuing root runs.
  const Work& skipped() const { return try_.skipped(); }
  Tape& tape(size_t task) { return try_.tape(task); }
  void init_tape(size_t task, Addr ip) { try_.init_tape(task, ip); }
  const SearchStats& stats() const { return try_.stats(); }

 private:
  // TryMonitor: a stop request, and the observer's progress reports
  bool should_stop() override { return stop_requested_.load(std::memory_order_relaxed); }
  const std::atomic<bool>* stop_flag() const override { return &stop_requested_; }
  void progress(const SearchStats& stats) override;
  // The current task's work so far: its counters less what continue_root skipped.
  Work task_work() const;
  // Runs res's program on its family's held-out instances (TaskResult::held_out_*).
  void run_held_out(TaskResult& res) const;
  void make_backend();
  // Points the root run ahead at the task after the current one, at the current phase (before
  // its first tape `next`), if that task's root run is one the driver may continue.
  void aim_ahead(size_t next);
  // The index after the last tape of the task whose first tape is try_.tasks()[first].
  size_t task_end(size_t first) const;

  const Experiment& x_;
  SearchObserver* observer_;
  Try try_;  // the code, the tasks and their tapes, the counters; the search of one half phase
  std::unique_ptr<PhaseBackend> backend_;
  std::unique_ptr<RootAhead> ahead_;  // Parallelism::root_ahead, with threads > 1
  JobLog job_log_;
  Parallelism parallelism_;
  size_t next_ = 0;
  bool failed_ = false;
  SearchStats task_base_;  // stats when the current task started
  int phase_ = 1;          // the phase being run
  int resume_phase_ = 0;   // restore(): the phase to resume at, 0 = none
  double task_wall0_ = 0;
  // set by a signal handler: a lock-free atomic store is safe there
  std::atomic<bool> stop_requested_{false};
  static_assert(std::atomic<bool>::is_always_lock_free);
  bool in_task_ = false;        // between a task's start and its end
  SearchStats stats_at_phase_;  // stats when the current phase began
  Work skipped_at_phase_;       // skipped() when the current phase began
  Work task_skipped_base_;      // skipped() when the current task started
  double task_wall_ = 0;        // the current task's wall time at its last phase end
  TaskResult* current_ = nullptr;
  Addr lsearch_base_ = 0;  // LSEARCH: a_frozen of the initial code
};

}  // namespace oops
