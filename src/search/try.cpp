#include "search/try.hpp"

#include <algorithm>
#include <cmath>

#include "machine/exec.hpp"
#include "search/root_ahead.hpp"

namespace oops {

Try::Try(const Experiment& x) : x_(x), m_(x.language(), x.limits), tasks_(x.tasks()) {
  tapes_.resize(tasks_.size());
  for (size_t f = 0; f < x.families.size(); ++f) {
    patterns_.push_back(x.initial_pattern(m_.lang, f));
    const std::vector<Value>& p = patterns_.back();
    TokenLevels tl;
    for (Token z = 1; z < static_cast<Token>(p.size()); ++z)
      if (p[z] > 0 &&
          std::find(tl.numerator.begin(), tl.numerator.end(), p[z]) == tl.numerator.end())
        tl.numerator.push_back(p[z]);
    std::sort(tl.numerator.rbegin(), tl.numerator.rend());
    for (size_t k = 0; k < tl.numerator.size(); ++k) {
      std::vector<std::pair<Token, int>> list;
      for (Token z = 1; z < static_cast<Token>(p.size()); ++z) {
        auto at = std::find(tl.numerator.begin(), tl.numerator.end(), p[z]);
        if (p[z] >= tl.numerator[k])
          list.push_back({z, static_cast<int>(at - tl.numerator.begin())});
      }
      tl.at_least.push_back(std::move(list));
    }
    levels_.push_back(std::move(tl));
  }
  grow_depths(64);
}

void Try::set_tasks(const std::vector<Task>& tasks) {
  tasks_ = tasks;
  tapes_.clear();
  tapes_.resize(tasks_.size());
}

void Try::add_task(const Task& task) {
  tasks_.push_back(task);
  tapes_.resize(tasks_.size());
}

Tape& Try::tape(size_t task) {
  if (!tapes_[task]) {
    const Task& t = tasks_[task];
    tapes_[task] = std::make_unique<Tape>(
        make_task_tape(m_.limits, m_.lang.max_token(), x_.families[t.family].domain, t.tape));
  }
  return *tapes_[task];
}

void Try::init_tape(size_t task, Addr ip) {
  init_task_tape(tape(task), ip, patterns_[tasks_[task].family]);
}

void Try::grow_depths(size_t depths) {
  depths_ = depths;
  rings_.resize(depths);
  path_epochs_.resize(depths);
  ended_.resize(depths);
}

Time Try::limit_of(double P) const {
  const double budget = P * static_cast<double>(T_);
  if (budget >= 9.0e18) return INT64_MAX;
  return static_cast<Time>(budget);  // floor: t <= P*T  <=>  t <= floor(P*T) for integer t
}

void Try::prepare_ring(const std::vector<size_t>& ring) {
  for (size_t k : ring) tape(k);
  tape_ptrs_.resize(tapes_.size());
  for (size_t k = 0; k < tapes_.size(); ++k) tape_ptrs_[k] = tapes_[k].get();
  largest_seen_.resize(tapes_.size());
  ring_runner_ = ring_runner(m_.lang, tape_ptrs_.data(), ring.data(), ring.size());
  ring_call_ = {.m = &m_, .log = &log_, .tapes = tape_ptrs_.data()};
}

RunResult Try::run_ring(Addr qp, Time& t, Time limit, const size_t* ring, size_t n, size_t& pos,
                        int64_t max_steps) {
  LoopCall& c = ring_call_;
  c.ring = ring;
  c.n = n;
  c.pos = pos;
  c.qp = qp;
  c.t = t;
  c.limit = limit;
  c.max_steps = max_steps;
  c.steps = stats_.instructions;
  const RunResult res = ring_runner_(c);
  t = c.t;
  pos = c.pos;
  stats_.instructions = c.steps;
  return res;
}

namespace {

// t_search_stop (machine/exec.hpp) is the flag of the Try running on this thread while it runs.
class SearchStopScope {
 public:
  explicit SearchStopScope(const std::atomic<bool>* flag) : before_(t_search_stop) {
    t_search_stop = flag;
  }
  ~SearchStopScope() { t_search_stop = before_; }
  SearchStopScope(const SearchStopScope&) = delete;
  SearchStopScope& operator=(const SearchStopScope&) = delete;

 private:
  const std::atomic<bool>* before_;
};

}  // namespace

bool Try::search(Addr qp, const std::vector<size_t>& ring, size_t first, Time t, double P,
                 SearchHooks* hooks) {
  const SearchStopScope stop_scope(stop_flag_);
  prepare_ring(ring);
  rings_[0] = ring;
  hooks_ = hooks;
  hooks_depth_ = hooks ? hooks->depth() : 0;
  cut_below_ = 0;
  bool done;
  try {
    root_qp_ = qp;
    done = try_rec(0, rings_[0].data(), ring.size(), first, t, P);
  } catch (...) {
    hooks_ = nullptr;
    throw;
  }
  hooks_ = nullptr;
  cut_below_ = 0;
  return done;
}

template <class Visit>
void Try::for_each_child(size_t depth, size_t task, const Tape& rt, Time t, double P, Token first,
                         Visit&& visit) {
  const double sum = static_cast<double>(rt.denominator());
  const TokenLevels& tl = levels_[tasks_[task].family];
  if (rt.get(Tape::CURP) == 0 && rt.get(Tape::BIASED) == 0 && tl.numerator.size() <= kMaxLevels) {
    // the requesting task still has its initial distribution: only the precomputed list of
    // tokens whose numerator fits the budget is visited (same children, same order)
    double lp[kMaxLevels];
    int fit = -1;
    for (size_t k = 0; k < tl.numerator.size(); ++k) {
      lp[k] = P * (static_cast<double>(tl.numerator[k]) / sum);
      if (limit_of(lp[k]) < t) break;
      fit = static_cast<int>(k);
    }
    if (fit < 0) return;
    const auto& list = tl.at_least[static_cast<size_t>(fit)];
    size_t i = 0;
    while (first > 1 && i < list.size() && list[i].first < first) ++i;
    for (; i < list.size(); ++i)
      if (!visit(list[i].first, lp[static_cast<size_t>(list[i].second)])) return;
    return;
  }
  // a changed distribution: the children whose numerator is at least the smallest that fits
  auto fits = [&](Value num) { return limit_of(P * (static_cast<double>(num) / sum)) >= t; };
  // children restore the pattern before they return, so it can be read in place
  const Cell* numerators = rt.cells() + rt.pat0(rt.get(Tape::CURP)) + 1;
  const Token max_token = m_.lang.max_token();
  // whether a child fits is monotone in its numerator: if the largest does not fit (as at most
  // of the search's leaves), no child does
  const Value largest = largest_numerator(task, rt, depth);
  if (largest <= 0 || !fits(largest)) return;
  const Value least = least_fitting(largest, fits, t, sum, P);
  // most tokens share a numerator, so a child's probability is computed once per run of them
  Value last_num = 0;
  double pz = 0;
  for (Token z = first; z <= max_token; ++z) {
    const Value num = numerators[z].v;
    if (num < least) continue;  // also every unused token number (least >= 1)
    if (num != last_num) {
      last_num = num;
      pz = P * (static_cast<double>(num) / sum);
    }
    if (!visit(z, pz)) return;
  }
}

void Try::children(const Node& node, Token first, std::vector<Child>& out) {
  if (!node.requester) return;
  for_each_child(node.depth, node.ring[node.pos], *node.requester, node.t, node.P, first,
                 [&](Token z, double pz) {
                   out.push_back({z, pz});
                   return true;
                 });
}

// Try (docs/search.md; the OOPS paper's Method 4.1). `ring` (n tasks) is the ring of this
// invocation: the parent's, shared until a task of it is solved, then a copy in rings_[depth].
// Between the loop and the final undo this invocation writes no tape cell (only q[qp+1]), so epoch
// stamps stand in for the paper's marks (docs/search.md, "Try").
bool Try::try_rec(size_t depth, const size_t* ring, size_t n, size_t pos, Time t, double P) {
  const Addr qp = root_qp_ + static_cast<Addr>(depth);
  if (depth + 1 >= depths_) [[unlikely]]
    grow_depths(2 * depths_);
  ++stats_.try_calls;
  const size_t mark = log_.mark();
  log_.next_epoch();
  path_epochs_[depth] = log_.epoch();
  const Time limit = limit_of(P);
  const Time t0 = t;
  const uint64_t steps0 = stats_.instructions;
  bool done = false, request = false;
  bool ended_here = false;  // some task of the ring ended right at this prefix's end (ended_)

  // step 1: run the ring, one instruction per task in turn, until a request, a halt, an
  // interruption, or every task is solved (the ring runner takes the turns and stops at the first
  // of these but a solved task of several, with ring[pos] the task it stopped at); the root of a
  // single task may continue where the previous phase's root run stopped
  const bool root_run = depth == 0 && n == 1 && qp == m_.a_frozen && root_continuable(ring[0]);
  while (n > 0 && t <= limit) {
    RunResult res;
    if (root_run) [[unlikely]]
      res = run_root(qp, ring[0], t, t0, limit, mark, steps0);
    else
      res = run_ring(qp, t, limit, ring, n, pos, INT64_MAX);
    if (res.stop == Stop::SOLVED) {
      if (n == 1) {
        // every task is solved: freeze (the tapes still show the solved states; record them)
        done = true;
        m_.a_frozen = qp;
        for (size_t k : solved_ring_) solved_results_[k] = tapes_[k]->domain->results(*tapes_[k]);
        n = 0;
        break;
      }
      std::vector<size_t>& own = rings_[depth];
      if (ring != own.data()) own.assign(ring, ring + n);
      if (any_at_end_) [[unlikely]]
        ended_here |= note_ended(depth, ring[pos], ended_here);
      own.erase(own.begin() + static_cast<std::ptrdiff_t>(pos));
      ring = own.data();
      if (--n == pos) pos = 0;
      continue;
    }
    request = res.stop == Stop::REQUEST;
    break;
  }
  if (ended_here && request) [[unlikely]] {
    pos = rejoin_ended(depth, ring, n, pos);
    ring = rings_[depth].data();
    n = rings_[depth].size();
  }
  if (stats_.instructions > steps0) ++stats_.tests;
  stats_.time_units += t - t0;
  if ((++progress_tick_ & part_poll_mask_) == 0) [[unlikely]]
    poll(depth);
  if (stop_flag_ && stop_flag_->load(std::memory_order_relaxed)) [[unlikely]]
    stopped_ = true;

  // step 3: the requesting task prices each token with its own current distribution; a split
  // search's hooks search the top of the tree
  if (stopped_) request = false;  // unwind: every level still restores its tapes
  const Tape* rt = request ? tapes_[ring[pos]].get() : nullptr;
  if (hooks_ && depth <= hooks_depth_) [[unlikely]] {
    done = hooks_->children(*this, {qp, depth, ring, n, pos, t, P, rt}) || done;
  } else if (request && !done && searching(depth)) {
    for_each_child(depth, ring[pos], *rt, t, P, 1, [&](Token z, double pz) {
      m_.set_code(qp + 1, z);
      done = try_rec(depth + 1, ring, n, pos, t, pz);
      return !done && searching(depth);
    });
  }

  // step 4: restore everything this invocation changed
  log_.undo_to(mark);
  return done;
}

// continue_root. In the prolongation half the root prefix is the most recent program, frozen,
// run on the newest task; a universal solver may run for many phases before T/2 covers it, and
// each phase would run it again from the start until the budget interrupts it. Execution is
// deterministic and, on a tape whose domain keeps nothing outside its cells and reads no budget
// (Domain::continuable), does not depend on the limit except where it stops. So the root runs in
// chunks of instructions (the loop stops a chunk at an instruction boundary: the instruction and
// its goal test done), the cells the run wrote (all logged since the root's mark) are kept with
// their values, the time and the instruction count at the last boundary, and the next root run of
// the same task, start, code and programs writes them back through the log and goes on from there
// if its limit covers that time. At most one chunk is run again. What the root decides and every
// counter as the paper counts them (tests, Try calls, instructions, time units) are those of the
// run from the start; skipped_ counts what was not executed (TaskResult::work).
bool Try::root_continuable(size_t task) const {
  const Tape& tp = *tape_ptrs_[task];
  return continue_root_ && root_fresh_ && !tp.world && tp.domain && tp.domain->continuable();
}

RunResult Try::run_root(Addr qp, size_t task, Time& t, Time t0, Time limit, size_t mark,
                        uint64_t steps0) {
  Tape& tp = *tape_ptrs_[task];
  RootState& r = root_;
  bool same_run = r.valid && r.task == task && r.which == tasks_[task] &&
                  r.start == m_.running_start && m_.has_frozen(r.frozen);
  // a state computed ahead (root_ahead.hpp) if it is further than this Try's own
  const uint64_t own = same_run && r.t <= limit - t0 ? r.instructions : 0;
  if (ahead_ && ahead_->take(task, tasks_[task], m_.running_start, m_, limit - t0, own, r))
    same_run = true;
  // while this runs, the thread ahead may use a core that would wait
  struct InRoot {
    RootAhead* ahead;
    explicit InRoot(RootAhead* a) : ahead(a) {
      if (ahead) ahead->set_driver_in_root(true);
    }
    ~InRoot() {
      if (ahead) ahead->set_driver_in_root(false);
    }
    InRoot(const InRoot&) = delete;
    InRoot& operator=(const InRoot&) = delete;
  } in_root(ahead_);
  if (same_run && r.t <= limit - t0) {
    r.restore_cells(log_, tp);
    t = t0 + r.t;
    stats_.instructions += r.instructions;
    skipped_.instructions += r.instructions;
    skipped_.time_units += r.t;
  }
  const size_t ring[] = {task};
  size_t pos = 0;
  for (;;) {
    const int64_t chunk = RootState::chunk_after(log_.mark() - mark);
    const RunResult res = run_ring(qp, t, limit, ring, 1, pos, chunk);
    if (res.stop != Stop::STEPS) return res;
    r.valid = false;
    if (!same_run) {
      r.task = task;
      r.which = tasks_[task];
      r.start = m_.running_start;
      r.frozen = m_.frozen();
      same_run = true;
    }
    r.t = t - t0;
    r.instructions = stats_.instructions - steps0;
    r.keep_cells(log_, mark, tp);
    r.valid = true;
    // a long run checks for a stop between chunks too
    if (poll_stop()) {
      stopped_ = true;
      return {Stop::INTERRUPT, nullptr};
    }
  }
}

Value Try::largest_numerator(size_t task, const Tape& tp, size_t depth) {
  const Cell* numerators = tp.cells() + tp.pat0(tp.get(Tape::CURP)) + 1;
  auto scan = [&] {
    Value largest = 0;
    for (Token z = 1; z <= m_.lang.max_token(); ++z) largest = std::max(largest, numerators[z].v);
    return largest;
  };
  // Pattern 0 changes only by a bias instruction while it is current, which counts itself in
  // BIASED, and along one path of the search tree BIASED only grows: pattern 0 is the one an
  // invocation on the path saw if BIASED is what it was then.
  if (tp.get(Tape::CURP) != 0) return scan();
  const Value biased = tp.get(Tape::BIASED);
  std::vector<LargestNumerator>& seen = largest_seen_[task];
  // entries of invocations that are no longer on the path are on top (they came later)
  while (!seen.empty() &&
         (seen.back().depth > depth || path_epochs_[seen.back().depth] != seen.back().epoch))
    seen.pop_back();
  if (!seen.empty() && seen.back().biased == biased) return seen.back().largest;
  const Value largest = scan();
  seen.push_back({path_epochs_[depth], depth, biased, largest});
  return largest;
}

template <class Fits>
Value Try::least_fitting(Value largest, const Fits& fits, Time t, double sum, double P) const {
  // fits(largest) holds and fits is monotone: first a guess from the budget rule (t <= P num/sum
  // T), taken if it is the exact boundary, else a binary search; both only ask fits()
  const double guess = std::ceil(static_cast<double>(t) * sum / (P * static_cast<double>(T_)));
  if (guess >= 1 && guess <= static_cast<double>(largest)) {
    const Value g = static_cast<Value>(guess);
    if (fits(g) && (g == 1 || !fits(g - 1))) return g;
  }
  if (fits(1)) return 1;
  Value lo = 1, hi = largest;  // !fits(lo), fits(hi)
  while (hi - lo > 1) {
    const Value mid = lo + (hi - lo) / 2;
    (fits(mid) ? hi : lo) = mid;
  }
  return hi;
}

double Try::child_p(const Tape& requester, Token z, double P) {
  return P * (static_cast<double>(requester.numerator(z)) /
              static_cast<double>(requester.denominator()));
}

void Try::begin_half(const HalfPhase& h) {
  for (size_t k : h.ring) init_tape(k, h.start);
  m_.running_start = h.start;
  solved_ring_ = h.ring;
  any_at_end_ = false;
  for (size_t k : h.ring)
    any_at_end_ = any_at_end_ ||
                  (tapes_[k]->domain && tapes_[k]->domain->goal_timing() == GoalTiming::AT_END);
  solved_results_.resize(tasks_.size());  // called on its own (bench, tests), no task has set it
  root_fresh_ = true;
}

PhaseSetup Try::setup(const HalfPhase& h) const {
  // a worker's code is the frozen code: the jobs' paths go on from its end
  if (h.root != m_.a_frozen)
    throw Error("parallel search: a half phase not at the frozen code's end");
  PhaseSetup s;
  s.frozen = m_.frozen();
  s.running_start = m_.running_start;
  s.tasks = tasks_;
  s.T = T_;
  s.root = h.root;
  s.ring = h.ring;
  s.first = h.first;
  s.P = h.P;
  s.continue_root = continue_root_;
  return s;
}

void Try::adopt(const PhaseSetup& s) {
  m_.restore(s.frozen);
  bool same_tasks = tasks_.size() <= s.tasks.size();
  for (size_t k = 0; same_tasks && k < tasks_.size(); ++k) same_tasks = tasks_[k] == s.tasks[k];
  if (!same_tasks) tapes_.clear();  // tapes of the same tasks are kept (re-initialised below)
  tasks_ = s.tasks;
  tapes_.resize(tasks_.size());
  // but not those of separate problems outside the ring, which no later half needs
  for (size_t k = 0; k < tapes_.size(); ++k)
    if (tapes_[k] && x_.families[tasks_[k].family].domain->separate_instances() &&
        std::find(s.ring.begin(), s.ring.end(), k) == s.ring.end())
      tapes_[k].reset();
  T_ = s.T;
  continue_root_ = s.continue_root;
  begin_half({s.root, s.running_start, s.ring, s.first, s.P});
  // every job undoes all it did: its root starts on the initial tapes
  solved_results_.assign(tasks_.size(), nlohmann::json());
}

[[gnu::cold, gnu::noinline]] bool Try::note_ended(size_t depth, size_t task, bool ended_before) {
  const Tape& tp = *tapes_[task];
  if (!tp.domain || tp.domain->goal_timing() != GoalTiming::AT_END) return false;
  if (!ended_before) ended_[depth].clear();  // left by an earlier invocation at this depth
  ended_[depth].push_back(task);
  return true;
}

[[gnu::cold, gnu::noinline]] size_t Try::rejoin_ended(size_t depth, const size_t* ring, size_t n,
                                                      size_t pos) {
  // a solution ends right on every task at once: the ended ones run the children's tokens too
  std::vector<size_t>& own = rings_[depth];
  const size_t requester = ring[pos];
  if (ring != own.data()) own.assign(ring, ring + n);
  own.insert(own.end(), ended_[depth].begin(), ended_[depth].end());
  std::sort(own.begin(), own.end());  // the half's ring order (ascending task numbers)
  return static_cast<size_t>(std::find(own.begin(), own.end(), requester) - own.begin());
}

[[gnu::cold, gnu::noinline]] void Try::poll(size_t depth) {
  if (!monitor_) return;
  if ((progress_tick_ & poll_mask_) == 0) {
    if (monitor_->should_stop()) stopped_ = true;
    monitor_->progress(stats_);
  }
  // the hooks are polled 16 times as often (a worker's job of the snake's may have only a few
  // hundred Try invocations, each running the physics)
  if (hooks_ && !stopped_) hooks_->poll(*this, depth);
}

}  // namespace oops
