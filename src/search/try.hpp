// Try (docs/search.md, "Try"; the OOPS paper's Method 4.1): the sequential depth-first search over
// one phase's prefixes with exact backtracking. It knows nothing of threads, processes or jobs: a
// phase backend that splits the search hooks in through SearchHooks, which search the children of
// the top of the tree in its place (docs/search.md, "Phase backends": the coordinator and the job
// walk of split.cpp and job_walk.cpp).
#pragma once

#include <algorithm>
#include <atomic>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "experiment/experiment.hpp"
#include "machine/domain.hpp"
#include "machine/interpreter.hpp"
#include "machine/model.hpp"
#include "search/job.hpp"
#include "search/stats.hpp"

namespace oops {

// What the search actually executed, beside what the paper counts (SearchStats): continuing a
// long root run from the previous phase's snapshot counts its instructions and time units as
// executed again, as the paper's search would, but skips them (continue_root in try.cpp).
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

class Try;

// A prefix of Try's search whose run requested a token (or did not: requester is null), as its
// children are priced and searched (Try::children, Try::search_child): the prefix q[..qp] at Try
// depth `depth`, its ring (n tasks, ring[pos] the requester), the time it ran to and its
// probability.
struct Node {
  Addr qp = 0;
  size_t depth = 0;
  const size_t* ring = nullptr;
  size_t n = 0, pos = 0;
  Time t = 0;
  double P = 0;
  const Tape* requester = nullptr;
};

// A child of a Node: its token and its probability.
struct Child {
  Token z;
  double p;
};

// How a split search hooks into Try (docs/search.md, "Phase backends"): at every invocation of
// Try depth <= depth(), after its step 1, the hooks search the children (through
// Try::search_child, in any order and any number, none if it did not request) instead of Try's own
// loop. A coordinator that hands small subtrees out as jobs sees every depth; a worker sees the
// path of its job and the job's parent. Sequential searches have none (one pointer test per
// invocation).
class SearchHooks {
 public:
  virtual ~SearchHooks() = default;
  // the deepest Try depth that the hooks see (SIZE_MAX: every one)
  virtual size_t depth() const = 0;
  // Searches the children of `node`; returns whether a solution was found.
  virtual bool children(Try& t, const Node& node) = 0;
  // Asked every 2^(k-4) invocations (Try::set_poll_every_power), at Try depth `depth`.
  virtual void poll(Try& /*t*/, size_t /*depth*/) {}
};

// Asked every few thousand Try invocations (and between the chunks of a long root run) whether to
// stop, and told the counters so far.
class TryMonitor {
 public:
  virtual ~TryMonitor() = default;
  virtual bool should_stop() = 0;
  // A flag Try reads after every invocation, so that a stop (a signal, a cancelled phase) does not
  // wait for the next poll: one invocation of a robot's Try may run the physics for milliseconds,
  // and a few thousand of them for minutes. nullptr: none.
  virtual const std::atomic<bool>* stop_flag() const { return nullptr; }
  virtual void progress(const SearchStats& /*stats*/) {}
};

// One half of a phase: Try from q[root] on `ring`, its tapes initialised for a program at `start`,
// ring[first] running first, with probability P.
struct HalfPhase {
  Addr root = 0, start = 0;
  std::vector<size_t> ring;
  size_t first = 0;
  double P = 0;
};

// continue_root (try.cpp): the state of a root run at a chunk boundary (an instruction boundary,
// its goal test done), and what identifies the run: the same task, start and frozen code give the
// same run, whose root prefix is all of the frozen code.
struct RootState {
  bool valid = false;
  size_t task = 0;
  Task which{};
  Addr start = 0;
  FrozenCode frozen;
  Time t = 0;                                    // time since the root began
  uint64_t instructions = 0;                     // instructions since the root began
  std::vector<std::pair<int64_t, Value>> cells;  // the cells the run wrote: index, value

  // The instructions of the next chunk of a run that has written `written` cells: chunks grow
  // with them, so that keeping them costs little beside running them.
  static int64_t chunk_after(size_t written) {
    return std::max(int64_t{1} << 16, 4 * static_cast<int64_t>(written));
  }
  // Keeps the cells of `tp` written since `mark` of `log` (each logged once: their current values).
  void keep_cells(const UndoLog& log, size_t mark, const Tape& tp) {
    cells.clear();
    for (const UndoLog::Entry* e = log.since(mark); e < log.top(); ++e)
      cells.push_back({e->cell - tp.cells(), e->cell->v});
  }
  // Writes the kept cells back into `tp` through `log`.
  void restore_cells(UndoLog& log, Tape& tp) const {
    for (const auto& [i, v] : cells) log.set(tp.cells()[i], v);
  }
};

class RootAhead;

class Try {
 public:
  explicit Try(const Experiment& x);
  Try(const Try&) = delete;
  Try& operator=(const Try&) = delete;

  const Experiment& experiment() const { return x_; }
  // The code, the tasks and the counters are the driver's to change between searches.
  Model& model() { return m_; }
  const Model& model() const { return m_; }
  const std::vector<Task>& tasks() const { return tasks_; }
  void set_tasks(const std::vector<Task>& tasks);  // drops the tapes
  void add_task(const Task& task);
  SearchStats& stats() { return stats_; }
  const SearchStats& stats() const { return stats_; }
  Work& skipped() { return skipped_; }  // counted but skipped by continue_root
  const Work& skipped() const { return skipped_; }
  // The solved tapes' results, by task, after a solution
  std::vector<nlohmann::json>& solved_results() { return solved_results_; }
  void set_T(Time T) { T_ = T; }
  Time T() const { return T_; }
  void set_continue_root(bool on) { continue_root_ = on; }
  bool continues_root() const { return continue_root_; }
  void forget_root() { root_ = {}; }  // the next root run starts from the beginning
  // Where root runs may find states computed ahead (root_ahead.hpp; nullptr: nowhere). A root run
  // continues from the furthest state its budget covers, its own or one from there.
  void set_root_ahead(RootAhead* ahead) { ahead_ = ahead; }
  bool stopped() const { return stopped_; }
  void set_stopped(bool s) { stopped_ = s; }
  void set_monitor(TryMonitor* m) {
    monitor_ = m;
    stop_flag_ = m ? m->stop_flag() : nullptr;
  }
  // The monitor is asked every 2^k Try invocations whether to stop (k = 12 unless a test asks
  // more often), and the hooks are polled every 2^(k-4) (SearchHooks::poll).
  void set_poll_every_power(int k) {
    poll_mask_ = (uint64_t{1} << k) - 1;
    part_poll_mask_ = poll_mask_ >> 4;
  }
  Tape& tape(size_t task);
  void init_tape(size_t task, Addr ip);
  // Frees the tape of `task` (made again if it is needed again): a task of separate problems
  // (Domain::separate_instances) is in no later ring, so a run of many keeps only the current
  // one's tapes.
  void drop_tape(size_t task) { tapes_[task].reset(); }

  // One Try over prefixes of code[1..qp] (docs/search.md, "Try") on the tasks `ring` (indices into
  // the task list), starting with ring[first], from time t with probability P at phase T. The
  // tapes must have been initialised. `hooks`: a split search's (SearchHooks).
  bool search(Addr qp, const std::vector<size_t>& ring, size_t first, Time t, double P,
              SearchHooks* hooks = nullptr);
  // Initialises the tapes of a half phase (and marks its root run as starting on fresh tapes), and
  // ends it; a backend runs search() in between.
  void begin_half(const HalfPhase& h);
  void end_half() { root_fresh_ = false; }

  // What hooks search with. The children of `node` from token `first` on, in the order Try's own
  // loop searches them: those whose budget fits (none if it did not request).
  void children(const Node& node, Token first, std::vector<Child>& out);
  // Searches the child z (probability pz) of `node`: Try's steps 1-4 on q[..qp] z.
  bool search_child(const Node& node, Token z, double pz) {
    m_.set_code(node.qp + 1, z);
    return try_rec(node.depth + 1, node.ring, node.n, node.pos, node.t, pz);
  }
  // The probability of the child z of `node` (it requested).
  static double child_p(const Node& node, Token z) { return child_p(*node.requester, z, node.P); }
  // Ends the loops of the depths < `depth` after their current child (SIZE_MAX: every loop): a
  // split search's cut below a solution, or a worker's giving away the rest of a depth.
  void cut_above(size_t depth) { cut_below_ = std::max(cut_below_, depth); }
  size_t cut_depth() const { return cut_below_; }
  // Whether a loop at Try depth `depth` goes on to its next child (no stop, no cut).
  bool searching(size_t depth) const { return !stopped_ && depth >= cut_below_; }

  // For phase backends that split a half phase. What a worker needs to search its jobs:
  PhaseSetup setup(const HalfPhase& h) const;
  // Makes this (worker's) code, tasks and phase the setup's, its tapes initialised for the half.
  void adopt(const PhaseSetup& s);

 private:
  // Try at depth `depth` on the prefix q[..root_qp_ + depth]
  bool try_rec(size_t depth, const size_t* ring, size_t n, size_t pos, Time t, double P);
  // The monitor's and the hooks' poll at Try depth `depth` (set_poll_every_power).
  void poll(size_t depth);
  // At Try depth `depth`, `task` of the ring stopped solved: if its goal is tested at the end, it
  // waits in ended_[depth] (cleared first unless `ended_before`); returns whether it does.
  bool note_ended(size_t depth, size_t task, bool ended_before);
  // Puts the tasks ended_[depth] back into the ring (rings_[depth], in the half's order) before
  // the children of a request; returns the requester's position there.
  size_t rejoin_ended(size_t depth, const size_t* ring, size_t n, size_t pos);
  // Calls visit(z, pz) for each child of the prefix q[..qp] that `rt` (task `task` of the ring, at
  // Try depth `depth`, time t, probability P) requested, from token `first` on, while it returns
  // true: the children whose budget fits, in ascending token order.
  template <class Visit>
  void for_each_child(size_t depth, size_t task, const Tape& rt, Time t, double P, Token first,
                      Visit&& visit);
  // The largest numerator of the distribution that `tp` (task `task`) requests a token with, at
  // the Try invocation of depth `depth`; remembered along the search path while it stays valid.
  Value largest_numerator(size_t task, const Tape& tp, size_t depth);
  // The smallest numerator in 1..largest whose child fits its budget, given that `largest` fits.
  template <class Fits>
  Value least_fitting(Value largest, const Fits& fits, Time t, double sum, double P) const;
  // Step 1 of the root Try invocation on one task's freshly initialised tape, from `t0` within
  // `limit`: run() in chunks, the state at the last chunk boundary kept (root_), and a root run
  // of the same program on the same task restarted from there (continue_root in try.cpp).
  RunResult run_root(Addr qp, size_t task, Time& t, Time t0, Time limit, size_t mark,
                     uint64_t steps0);
  // Whether the root run on `task` may be continued (its domain allows it, the tapes are fresh).
  bool root_continuable(size_t task) const;
  // Makes the tapes of `ring` and chooses the ring runner for the Try over it and its sub-rings.
  void prepare_ring(const std::vector<size_t>& ring);
  // The probability of the child z of a prefix with probability P that `requester` requested.
  static double child_p(const Tape& requester, Token z, double P);
  Time limit_of(double P) const;
  bool poll_stop() { return monitor_ && monitor_->should_stop(); }

  const Experiment& x_;
  Model m_;
  std::vector<Task> tasks_;
  std::vector<std::unique_ptr<Tape>> tapes_;  // one per task, made when first needed
  std::vector<Tape*> tape_ptrs_;              // tapes_ as the ring runner reads them (prepare_ring)
  Runner ring_runner_ = nullptr;              // the interpreter of the Try's ring (prepare_ring)
  LoopCall ring_call_;  // its call: the model, the log and the tapes set once, the rest per call
  // Runs ring[0..n-1] from pos on code q[1..qp] within limit, at most max_steps instructions for
  // a ring of one (ring_runner_ through ring_call_); t, pos and the instruction count follow it.
  RunResult run_ring(Addr qp, Time& t, Time limit, const size_t* ring, size_t n, size_t& pos,
                     int64_t max_steps);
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
  RootState root_;              // the last root run at its last chunk boundary (continue_root)
  RootAhead* ahead_ = nullptr;  // set_root_ahead()
  bool continue_root_ = true;
  bool root_fresh_ = false;  // begin_half(): the root Try starts on freshly initialised tapes
  Work skipped_;             // instructions and time units counted but skipped by continue_root
  // What Try keeps per depth has room for depths_ (a member: its vectors' sizes would be divided
  // out on every invocation).
  void grow_depths(size_t depths);
  size_t depths_ = 0;
  std::vector<std::vector<size_t>> rings_;  // a Try depth's own ring, once a task of it is solved
  // the tasks of a depth's ring that ended solved at its prefix's end (GoalTiming::AT_END): out of
  // the ring while the others run, back in it for the children, whose tokens they run too
  std::vector<std::vector<size_t>> ended_;
  bool any_at_end_ = false;  // begin_half(): a task of the half's ring is tested at its end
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
  bool stopped_ = false;
  std::vector<size_t> solved_ring_;  // the ring of the half being searched
  std::vector<nlohmann::json> solved_results_;
  uint64_t progress_tick_ = 0, poll_mask_ = 4095, part_poll_mask_ = 255;
  const std::atomic<bool>* stop_flag_ = nullptr;  // the monitor's, read after every invocation
  TryMonitor* monitor_ = nullptr;

  Addr root_qp_ = 0;              // the prefix at Try depth 0 (search()): q[..root_qp_ + depth]
  SearchHooks* hooks_ = nullptr;  // a split search's (search())
  size_t hooks_depth_ = 0;        // hooks_->depth()
  size_t cut_below_ = 0;          // the loops of depth < cut_below_ end (cut_above)
};

}  // namespace oops
