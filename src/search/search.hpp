// OOPS search (docs/search.md): Try, the depth-first search over self-delimiting prefixes with
// exact backtracking, and the incremental driver that gives half of each phase's budget to
// prolongations of the most recent program and half to fresh programs (the paper's Method 4.2),
// freezing each solution. Everything here is a deterministic function of the experiment: time is
// virtual.
#pragma once

#include <chrono>
#include <csignal>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiment/experiment.hpp"
#include "machine/domain.hpp"
#include "machine/interpreter.hpp"
#include "machine/model.hpp"

namespace oops {

// a op b field by field, for a record with a field list (SearchStats, Work)
template <class R, class Op>
R combine_fields(const R& a, const R& b, Op op) {
  R r = a;
  R::fields([&](const char*, auto& x, const auto& y) { x = op(x, y); }, r, b);
  return r;
}

struct SearchStats {
  uint64_t try_calls = 0;     // Try invocations (docs/search.md, "Counts")
  uint64_t tests = 0;         // Try invocations that executed at least one instruction
  uint64_t instructions = 0;  // instructions executed
  Time time_units = 0;        // virtual time charged, summed over all prefixes

  // The list of the counters, with their names in the run files: calls f(name, c.field...) for
  // each field, in the order above, with that field of each of `c` (none: f(name) alone). Their
  // JSON (put_fields), the sums and the checks walk it rather than name the fields again.
  template <class F, class... C>
  static void fields(F&& f, C&... c) {
    f("try_calls", c.try_calls...);
    f("tests", c.tests...);
    f("instructions", c.instructions...);
    f("time_units", c.time_units...);
  }
  SearchStats operator+(const SearchStats& o) const {
    return combine_fields(*this, o, std::plus<>());
  }
  SearchStats operator-(const SearchStats& o) const {
    return combine_fields(*this, o, std::minus<>());
  }
};

// What the search actually executed, beside what the paper counts (SearchStats): continuing a
// long root run from the previous phase's snapshot counts its instructions and time units as
// executed again, as the paper's search would, but skips them (continue_root in search.cpp).
struct Work {
  uint64_t instructions = 0;
  Time time_units = 0;

  // the fields, as SearchStats::fields
  template <class F, class... W>
  static void fields(F&& f, W&... w) {
    f("instructions", w.instructions...);
    f("time_units", w.time_units...);
  }
  // all that `s` counted, as if nothing was skipped
  static Work counted(const SearchStats& s) { return {s.instructions, s.time_units}; }
  Work operator+(const Work& o) const { return combine_fields(*this, o, std::plus<>()); }
  Work operator-(const Work& o) const { return combine_fields(*this, o, std::minus<>()); }
};

// A record with a field list (SearchStats, Work) in JSON: put_fields writes each field into the
// object j beside what it holds (a task's entry in summary.json holds its counters so), and
// get_fields reads them back (nlohmann's exception for a missing or mistyped one).
template <class R>
void put_fields(nlohmann::json& j, const R& r) {
  R::fields([&](const char* name, const auto& v) { j[name] = v; }, r);
}
template <class R>
void get_fields(const nlohmann::json& j, R& r) {
  R::fields([&](const char* name, auto& v) { v = j.at(name).get<std::decay_t<decltype(v)>>(); }, r);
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
  std::string name;  // e.g. "hanoi n=3"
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
  std::vector<Token> code;  // q[1..a_frozen]
  Addr a_frozen = 0, a_last = 0;
  std::vector<Program> discovered;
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

class Searcher {
 public:
  explicit Searcher(const Experiment& x, SearchObserver* observer = nullptr);
  ~Searcher();

  const Experiment& experiment() const { return x_; }
  const Model& model() const { return m_; }
  size_t tasks_done() const { return next_; }
  size_t task_count() const { return tasks_.size(); }
  bool finished() const { return next_ >= tasks_.size() || failed_; }

  // Solves the next task of the sequence (or gives up at max_phase) and returns its result.
  // If a stop was requested meanwhile, returns early with `stopped` set; the state() taken at the
  // last phase boundary then continues the search exactly.
  TaskResult solve_next();
  // Asks a running search to stop soon (from a signal handler: it only sets a flag).
  void request_stop() { stop_requested_ = 1; }
  bool stopped() const { return stopped_; }

  // The state at the current phase boundary (valid inside SearchObserver calls and between
  // tasks), and the way back into it. restore() requires a Searcher of the same experiment.
  SearchState state() const;
  void restore(const SearchState& st);

  // Worker threads for the phases' searches (1: search in this thread). The split of the search
  // tree and the merge make every result and count exactly those of the sequential search.
  void set_threads(int n) { threads_ = n < 1 ? 1 : n; }
  int threads() const { return threads_; }
  // How the tree is split (tests): subtrees below split_fraction of a phase's probability become
  // jobs, and only phases with a budget P*T of at least min_budget are split.
  void set_parallel_grain(double split_fraction, double min_budget) {
    split_fraction_ = split_fraction;
    min_parallel_budget_ = min_budget;
  }
  uint64_t jobs_handed_out() const { return jobs_handed_out_; }  // over all parallel Try calls
  uint64_t solutions_from_jobs() const { return solutions_from_jobs_; }

  // One Try over prefixes of code[1..qp] (docs/search.md, "Try") on the tasks `ring` (indices into
  // the experiment's task list), starting with ring[first], from time t with probability P at phase
  // T. Public for tests; the tapes must have been initialised.
  bool try_prefix(Addr qp, const std::vector<size_t>& ring, size_t first, Time t, double P);
  // One half of a phase as solve_next() runs it (bench, tests): Try from q[qp] on `ring`, its tapes
  // initialised for a program starting at `start`, with probability P at the phase set_T() set.
  bool search_phase(Addr qp, Addr start, const std::vector<size_t>& ring, size_t first, double P);
  void set_T(Time T) { T_ = T; }
  // Whether a phase's root run of one task continues from where the previous phase's left it
  // (on by default; off for tests that compare).
  void set_continue_root(bool on) { continue_root_ = on; }
  // The instructions and time units counted in stats() but skipped by continuing root runs.
  const Work& skipped() const { return skipped_; }
  Tape& tape(size_t task);
  void init_tape(size_t task, Addr ip);
  const SearchStats& stats() const { return stats_; }

 private:
  bool try_rec(Addr qp, size_t depth, const size_t* ring, size_t n, size_t pos, Time t, double P);
  // The largest numerator of the distribution that `tp` (task `task`) requests a token with, at
  // the Try invocation of depth `depth`; remembered along the search path while it stays valid.
  Value largest_numerator(size_t task, const Tape& tp, size_t depth);
  // The smallest numerator in 1..largest whose child fits its budget, given that `largest` fits.
  template <class Fits>
  Value least_fitting(Value largest, const Fits& fits, Time t, double sum, double P) const;
  // Step 1 of the root Try invocation on one task's freshly initialised tape, from `t0` within
  // `limit`: run() in chunks, the state at the last chunk boundary kept (root_), and a root run
  // of the same program on the same task restarted from there (continue_root in search.cpp).
  RunResult run_root(Addr qp, size_t task, Time& t, Time t0, Time limit, size_t mark,
                     uint64_t steps0);
  // Whether the root run on `task` may be continued (its domain allows it, the tapes are fresh).
  bool root_continuable(size_t task) const;
  // The current task's work so far: its counters less what continue_root skipped.
  Work task_work() const;
  // Makes the tapes of `ring` and chooses the ring runner for the Try over it and its sub-rings.
  void prepare_ring(const std::vector<size_t>& ring);
  // A coordinator's step 3 for one child (prefix q[..qp+1] = z with probability pz): a small
  // subtree joins `batch`, handed out as one job before the next big subtree and at the end.
  bool try_child(Addr qp, Token z, size_t depth, const size_t* ring, size_t n, size_t pos, Time t,
                 double pz);
  // The probability of the child z of a prefix with probability P that `requester` requested.
  static double child_p(const Tape& requester, Token z, double P);
  void hand_out(Addr qp, const std::vector<Token>& batch);
  Time limit_of(double P) const;
  // search_phase split over the worker threads (when that pays)
  bool search_parallel(Addr qp, Addr start, const std::vector<size_t>& ring, size_t first,
                       double P);
  // Makes this (worker) searcher's frozen code, tasks and phase those of `o`.
  void adopt(const Searcher& o);
  // Worker: runs one job of `par` (replays its path, then searches the subtree below it).
  struct Parallel;
  struct ParallelJob;
  void run_job(Parallel& par, size_t index, const ParallelJob& job);
  static bool job_cancelled(const Parallel& par, size_t index);

  const Experiment& x_;
  SearchObserver* observer_;
  Model m_;
  std::vector<Task> tasks_;
  std::vector<std::unique_ptr<Tape>> tapes_;  // one per task, made when first needed
  std::vector<Tape*> tape_ptrs_;              // tapes_ as the ring runner reads them (prepare_ring)
  Runner ring_runner_ = nullptr;              // the interpreter of the Try's ring (prepare_ring)
  std::vector<std::vector<Value>> patterns_;  // initial distribution per family
  // A family's initial distribution by numerator level: level k has the k-th largest distinct
  // numerator; at_least[k] lists, in ascending token order, the tokens whose numerator is at
  // least that level's, with their level. Whether a child fits its budget is monotone in its
  // numerator, so the children that can run are one such list.
  struct TokenLevels {
    std::vector<Value> numerator;
    std::vector<std::vector<std::pair<Token, int>>> at_least;
  };
  std::vector<TokenLevels> levels_;
  static constexpr size_t kMaxLevels = 16;  // more distinct numerators take the general path
  UndoLog log_;
  // continue_root: the state of the last root run at its last chunk boundary, and what identifies
  // the run (the same task, start, code and programs give the same run)
  struct RootSnapshot {
    bool valid = false;
    size_t task = 0;
    Task which{};
    Addr qp = 0, start = 0;
    std::vector<Token> code;  // q[1..qp]
    std::vector<Program> discovered;
    Time t = 0;                                    // time since the root began
    uint64_t instructions = 0;                     // instructions since the root began
    std::vector<std::pair<int64_t, Value>> cells;  // the cells the run wrote: index, value
  };
  RootSnapshot root_;
  bool continue_root_ = true;
  bool root_fresh_ = false;  // search_phase(): the root Try starts on freshly initialised tapes
  Work skipped_;             // instructions and time units counted but skipped by continue_root
  Work skipped_at_phase_;    // skipped_ when the current phase began
  Work task_skipped_base_;   // skipped_ when the current task started
  std::vector<std::vector<size_t>> rings_;  // a Try depth's own ring, once a task of it is solved
  std::vector<uint64_t> path_epochs_;  // the epoch of the Try invocation at each depth of the path
  // largest_numerator(): per task, the largest numerator of pattern 0 as invocations on the path
  // (named by depth and epoch) found it, with the task's BIASED count then; newest last
  struct LargestNumerator {
    uint64_t epoch;
    size_t depth;
    Value biased, largest;
  };
  std::vector<std::vector<LargestNumerator>> largest_seen_;
  Time T_ = 2;
  SearchStats stats_;
  size_t next_ = 0;
  bool failed_ = false;
  SearchStats task_base_;  // stats_ when the current task started
  int phase_ = 1;          // the phase being run
  int resume_phase_ = 0;   // restore(): the phase to resume at, 0 = none
  double task_wall0_ = 0;
  volatile sig_atomic_t stop_requested_ = 0;
  bool stopped_ = false;
  bool in_task_ = false;             // between a task's start and its end
  SearchStats stats_at_phase_;       // stats_ when the current phase began
  double task_wall_ = 0;             // the current task's wall time at its last phase end
  std::vector<size_t> solved_ring_;  // the ring of the successful search
  std::vector<nlohmann::json> solved_results_;
  TaskResult* current_ = nullptr;
  uint64_t progress_tick_ = 0;
  Addr lsearch_base_ = 0;  // LSEARCH: a_frozen of the initial code

  // parallel search (search_parallel): in the coordinating searcher, par_ while it hands out
  // subtrees; in a worker, the job being replayed and how it is cancelled
  int threads_ = 1;
  double split_fraction_ = 1.0 / 4096;  // thousands of jobs per Try, none holding much of the work
  double min_parallel_budget_ = 1 << 20;  // smaller phases are not worth the threads
  uint64_t jobs_handed_out_ = 0, solutions_from_jobs_ = 0;
  std::vector<std::unique_ptr<Searcher>> workers_;
  Parallel* par_ = nullptr;  // coordinator: subtrees of probability <= par_'s split go to jobs
  Addr par_root_ = 0;        // coordinator: qp of the phase's root
  bool cut_ = false;         // coordinator: a job found a solution, stop handing out more
  std::vector<std::vector<Token>> batches_;  // coordinator: each depth's children for its next job
  const Token* replay_ = nullptr;  // worker: the job's path q[root+1..], replayed before searching
  size_t replay_len_ = 0;
  const std::vector<Token>* replay_batch_ =
      nullptr;                   // worker: the job's children (set while replaying)
  SearchStats job_stats_;        // worker: counters of the job's subtree
  Parallel* job_par_ = nullptr;  // worker: the call whose job it runs (for cancellation)
  size_t job_index_ = 0;
};

}  // namespace oops
