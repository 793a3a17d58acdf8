#include "search/search.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "machine/domain.hpp"

namespace oops {

// One parallel Try (search_parallel). The coordinator walks the top of the search tree as the
// sequential search would and hands each subtree whose probability is at most `split` to a job,
// in depth-first order; workers take jobs in that order. Job i's counters are those of its
// subtree, `before` the coordinator's counters when it handed the job out, so the sequential
// search's counters at the end of job i are before_i + the sum of jobs 0..i. The first job (in
// order) that finds a solution is the sequential search's solution; later jobs are cancelled.
struct Searcher::ParallelJob {
  std::vector<Token> path;   // q[root+1 .. qp]: the prefix of the subtrees' parent
  std::vector<Token> batch;  // the children of that parent whose subtrees are the job
  SearchStats before;        // the coordinator's counters when the job was handed out
};

struct Searcher::Parallel {
  Addr root = 0;  // the Try's qp
  std::vector<size_t> ring;
  size_t first = 0;
  double P = 0, split = 0;

  using Job = ParallelJob;
  struct Result {
    bool finished = false, solved = false;
    SearchStats stats;
    std::vector<Token> solution;          // q[root+1 .. a_frozen] when solved
    std::vector<nlohmann::json> results;  // the solved tapes' results, by task
  };
  std::mutex mu;
  std::condition_variable work_cv, done_cv;
  std::deque<Job> jobs;  // a deque: a worker's reference to a job stays valid while more come
  std::deque<Result> results;
  size_t next = 0;       // the next job a worker takes
  size_t finished = 0;   // jobs with a result
  bool emitting = true;  // the coordinator may still hand out jobs
  std::atomic<size_t> first_solved{SIZE_MAX};
  std::atomic<bool> stop{false};
  std::string error;  // a worker's exception, rethrown by the coordinator
};

namespace {
// how many jobs the coordinator may hand out ahead of the workers
constexpr size_t kJobsAhead = 256;
// a root run goes in chunks of at least this many instructions (continue_root)
constexpr int64_t kRootChunk = int64_t{1} << 16;

// the frozen part of `m`, as a SearchState holds it
void put_frozen(const Model& m, SearchState& st) {
  st.code.assign(m.code.begin() + 1, m.code.begin() + m.a_frozen + 1);
  st.a_frozen = m.a_frozen;
  st.a_last = m.a_last;
  st.discovered = m.discovered;
}
}  // namespace

SearchState state_after(const Experiment& x, const std::vector<std::string>& found) {
  Model m(x.language(), x.limits);
  std::vector<std::vector<Token>> programs;
  for (const std::string& p : found) programs.push_back(m.lang.parse(p));
  m.setup_programs(programs, {});
  SearchState st;
  put_frozen(m, st);
  st.tasks = x.tasks();
  return st;
}

bool Searcher::job_cancelled(const Parallel& par, size_t index) {
  return par.stop.load(std::memory_order_relaxed) ||
         par.first_solved.load(std::memory_order_relaxed) < index;
}

Searcher::Searcher(const Experiment& x, SearchObserver* observer)
    : x_(x), observer_(observer), m_(x.language(), x.limits), tasks_(x.tasks()) {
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
  rings_.resize(64);
  path_epochs_.resize(rings_.size());
  lsearch_base_ = m_.a_frozen;
}

Searcher::~Searcher() = default;

Tape& Searcher::tape(size_t task) {
  if (!tapes_[task]) {
    const Task& t = tasks_[task];
    tapes_[task] = std::make_unique<Tape>(
        make_task_tape(m_.limits, m_.lang.max_token(), x_.families[t.family].domain, t.instance));
  }
  return *tapes_[task];
}

void Searcher::init_tape(size_t task, Addr ip) {
  init_task_tape(tape(task), ip, patterns_[tasks_[task].family]);
}

Time Searcher::limit_of(double P) const {
  const double budget = P * static_cast<double>(T_);
  if (budget >= 9.0e18) return INT64_MAX;
  return static_cast<Time>(budget);  // floor: t <= P*T  <=>  t <= floor(P*T) for integer t
}

void Searcher::prepare_ring(const std::vector<size_t>& ring) {
  for (size_t k : ring) tape(k);
  tape_ptrs_.resize(tapes_.size());
  for (size_t k = 0; k < tapes_.size(); ++k) tape_ptrs_[k] = tapes_[k].get();
  largest_seen_.resize(tapes_.size());
  ring_runner_ = ring_runner(tape_ptrs_.data(), ring.data(), ring.size());
}

bool Searcher::try_prefix(Addr qp, const std::vector<size_t>& ring, size_t first, Time t,
                          double P) {
  prepare_ring(ring);
  rings_[0] = ring;
  return try_rec(qp, 0, rings_[0].data(), ring.size(), first, t, P);
}

// Try (docs/search.md; the OOPS paper's Method 4.1). `ring` (n tasks) is the ring of this
// invocation: the parent's, shared until a task of it is solved, then a copy in rings_[depth].
// Between the loop and the final undo this invocation writes no tape cell (only q[qp+1]), so epoch
// stamps stand in for the paper's marks (docs/search.md, "Try").
bool Searcher::try_rec(Addr qp, size_t depth, const size_t* ring, size_t n, size_t pos, Time t,
                       double P) {
  if (depth + 1 >= rings_.size()) {
    rings_.resize(rings_.size() * 2);
    path_epochs_.resize(rings_.size());
  }
  ++stats_.try_calls;
  const size_t mark = log_.mark();
  log_.next_epoch();
  path_epochs_[depth] = log_.epoch();
  const Time limit = limit_of(P);
  const Time t0 = t;
  const uint64_t steps0 = stats_.instructions;
  bool done = false, request = false;

  // step 1: run the ring, one instruction per task in turn, until a request, a halt, an
  // interruption, or every task is solved (the ring runner takes the turns and stops at the first
  // of these but a solved task of several, with ring[pos] the task it stopped at); the root of a
  // single task may continue where the previous phase's root run stopped
  const bool root_run = depth == 0 && n == 1 && root_continuable(ring[0]);
  while (n > 0 && t <= limit) {
    RunResult res;
    if (root_run) [[unlikely]]
      res = run_root(qp, ring[0], t, t0, limit, mark, steps0);
    else
      res = ring_runner_(m_, qp, log_, t, limit, tape_ptrs_.data(), ring, n, pos, INT64_MAX,
                         stats_.instructions, nullptr);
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
      own.erase(own.begin() + static_cast<std::ptrdiff_t>(pos));
      ring = own.data();
      if (--n == pos) pos = 0;
      continue;
    }
    request = res.stop == Stop::REQUEST;
    break;
  }
  if (stats_.instructions > steps0) ++stats_.tests;
  stats_.time_units += t - t0;
  if ((++progress_tick_ & 4095) == 0) {
    if (stop_requested_ || (job_par_ && job_cancelled(*job_par_, job_index_))) stopped_ = true;
    if (observer_ && current_) observer_->progress(*current_, T_, stats_ - task_base_);
  }

  // step 3: the requesting task prices each token with its own current distribution
  if (stopped_) request = false;  // unwind: every level still restores its tapes
  const Tape* rt = request ? tapes_[ring[pos]].get() : nullptr;
  if (replay_batch_ && depth <= replay_len_) {
    // a worker replaying its job: along the path to the job's parent, then the job's children,
    // each priced as the coordinator did
    if (!request) {
      if (!stopped_) throw Error("parallel search: a job's replay did not reach its request");
    } else if (depth < replay_len_) {
      const Token z = replay_[depth];
      m_.set_code(qp + 1, z);
      done = try_rec(qp + 1, depth + 1, ring, n, pos, t, child_p(*rt, z, P));
    } else {
      const SearchStats before = stats_;
      for (size_t i = 0; i < replay_batch_->size() && !done && !stopped_; ++i) {
        const Token z = (*replay_batch_)[i];
        m_.set_code(qp + 1, z);
        done = try_rec(qp + 1, depth + 1, ring, n, pos, t, child_p(*rt, z, P));
      }
      job_stats_ = stats_ - before;
    }
  } else if (request && rt->get(Tape::CURP) == 0 && rt->get(Tape::BIASED) == 0 &&
             levels_[tasks_[ring[pos]].family].numerator.size() <= kMaxLevels) {
    // the requesting task still has its initial distribution: only the precomputed list of
    // tokens whose numerator fits the budget is visited (same children, same order)
    const TokenLevels& tl = levels_[tasks_[ring[pos]].family];
    const double sum = static_cast<double>(rt->denominator());
    double lp[kMaxLevels];
    int fit = -1;
    for (size_t k = 0; k < tl.numerator.size(); ++k) {
      lp[k] = P * (static_cast<double>(tl.numerator[k]) / sum);
      if (limit_of(lp[k]) < t) break;
      fit = static_cast<int>(k);
    }
    if (fit >= 0) {
      const auto& list = tl.at_least[static_cast<size_t>(fit)];
      for (size_t i = 0; i < list.size() && !done && !stopped_ && !cut_; ++i) {
        const Token z = list[i].first;
        const double pz = lp[static_cast<size_t>(list[i].second)];
        if (par_) [[unlikely]] {
          done = try_child(qp, z, depth, ring, n, pos, t, pz);
        } else {
          m_.set_code(qp + 1, z);
          done = try_rec(qp + 1, depth + 1, ring, n, pos, t, pz);
        }
      }
    }
  } else if (request) {
    // a changed distribution: the children whose numerator is at least the smallest that fits
    const double sum = static_cast<double>(rt->denominator());
    auto fits = [&](Value num) { return limit_of(P * (static_cast<double>(num) / sum)) >= t; };
    // children restore the pattern before they return, so it can be read in place
    const Cell* numerators = rt->cells() + rt->pat0(rt->get(Tape::CURP)) + 1;
    const Token max_token = m_.lang.max_token();
    // whether a child fits is monotone in its numerator: if the largest does not fit (as at most
    // of the search's leaves), no child does
    const Value largest = largest_numerator(ring[pos], *rt, depth);
    if (largest > 0 && fits(largest)) {
      const Value least = least_fitting(largest, fits, t, sum, P);
      // most tokens share a numerator, so a child's probability is computed once per run of them
      Value last_num = 0;
      double pz = 0;
      for (Token z = 1; z <= max_token; ++z) {
        const Value num = numerators[z].v;
        if (num < least) continue;  // also every unused token number (least >= 1)
        if (done || stopped_ || cut_) break;
        if (num != last_num) {
          last_num = num;
          pz = P * (static_cast<double>(num) / sum);
        }
        if (par_) [[unlikely]] {
          done = try_child(qp, z, depth, ring, n, pos, t, pz);
        } else {
          m_.set_code(qp + 1, z);
          done = try_rec(qp + 1, depth + 1, ring, n, pos, t, pz);
        }
      }
    }
  }
  if (par_ && depth < batches_.size() && !batches_[depth].empty()) {
    if (!done && !stopped_ && !cut_) hand_out(qp, batches_[depth]);
    batches_[depth].clear();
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
bool Searcher::root_continuable(size_t task) const {
  const Tape& tp = *tape_ptrs_[task];
  return continue_root_ && root_fresh_ && !tp.world && tp.domain && tp.domain->continuable();
}

RunResult Searcher::run_root(Addr qp, size_t task, Time& t, Time t0, Time limit, size_t mark,
                             uint64_t steps0) {
  Tape& tp = *tape_ptrs_[task];
  RootSnapshot& r = root_;
  bool same_run =
      r.valid && r.task == task && r.which.family == tasks_[task].family &&
      r.which.instance == tasks_[task].instance && r.qp == qp && r.start == m_.running_start &&
      r.discovered == m_.discovered &&
      std::equal(r.code.begin(), r.code.end(), m_.code.begin() + 1, m_.code.begin() + qp + 1);
  if (same_run && r.t <= limit - t0) {
    for (const auto& [i, v] : r.cells) log_.set(tp.cells()[i], v);
    t = t0 + r.t;
    stats_.instructions += r.instructions;
    skipped_.instructions += r.instructions;
    skipped_.time_units += r.t;
  }
  const size_t ring[] = {task};
  size_t pos = 0;
  for (;;) {
    // chunks grow with the cells written, so that keeping them costs little beside running them
    const int64_t chunk = std::max(kRootChunk, 4 * static_cast<int64_t>(log_.mark() - mark));
    const RunResult res = ring_runner_(m_, qp, log_, t, limit, tape_ptrs_.data(), ring, 1, pos,
                                       chunk, stats_.instructions, nullptr);
    if (res.stop != Stop::STEPS) return res;
    r.valid = false;
    if (!same_run) {
      r.task = task;
      r.which = tasks_[task];
      r.qp = qp;
      r.start = m_.running_start;
      r.code.assign(m_.code.begin() + 1, m_.code.begin() + qp + 1);
      r.discovered = m_.discovered;
      same_run = true;
    }
    r.t = t - t0;
    r.instructions = stats_.instructions - steps0;
    r.cells.clear();
    for (const UndoLog::Entry* e = log_.since(mark); e < log_.top(); ++e)
      r.cells.push_back({e->cell - tp.cells(), e->cell->v});
    r.valid = true;
    // a long run checks for a stop between chunks too
    if (stop_requested_ || (job_par_ && job_cancelled(*job_par_, job_index_))) {
      stopped_ = true;
      return {Stop::INTERRUPT, nullptr};
    }
  }
}

Value Searcher::largest_numerator(size_t task, const Tape& tp, size_t depth) {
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
Value Searcher::least_fitting(Value largest, const Fits& fits, Time t, double sum, double P) const {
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

bool Searcher::try_child(Addr qp, Token z, size_t depth, const size_t* ring, size_t n, size_t pos,
                         Time t, double pz) {
  if (batches_.size() <= depth) batches_.resize(depth + 1);
  std::vector<Token>& batch = batches_[depth];
  // a small subtree joins the current job; a big one is searched here, after the job so far
  // (depth-first order)
  if (pz <= par_->split) {
    batch.push_back(z);
    return false;
  }
  if (!batch.empty()) {
    hand_out(qp, batch);
    batches_[depth].clear();
    if (cut_ || stopped_) return false;
  }
  m_.set_code(qp + 1, z);
  return try_rec(qp + 1, depth + 1, ring, n, pos, t, pz);
}

double Searcher::child_p(const Tape& requester, Token z, double P) {
  return P * (static_cast<double>(requester.numerator(z)) /
              static_cast<double>(requester.denominator()));
}

void Searcher::hand_out(Addr qp, const std::vector<Token>& batch) {
  Parallel& par = *par_;
  std::unique_lock<std::mutex> lk(par.mu);
  while (par.jobs.size() - par.next >= kJobsAhead && !par.stop &&
         par.first_solved.load() == SIZE_MAX) {
    par.done_cv.wait_for(lk, std::chrono::milliseconds(50));
    if (stop_requested_) {
      stopped_ = true;
      par.stop = true;
    }
  }
  if (par.first_solved.load() != SIZE_MAX) cut_ = true;  // no later job can matter
  if (par.stop || cut_) return;
  par.jobs.push_back({std::vector<Token>(m_.code.begin() + par.root + 1, m_.code.begin() + qp + 1),
                      batch, stats_});
  ++jobs_handed_out_;
  par.results.emplace_back();
  lk.unlock();
  par.work_cv.notify_one();
}

bool Searcher::search_phase(Addr qp, Addr start, const std::vector<size_t>& ring, size_t first,
                            double P) {
  for (size_t k : ring) init_tape(k, start);
  m_.running_start = start;
  solved_ring_ = ring;
  solved_results_.resize(tasks_.size());  // called on its own (bench, tests), no task has set it
  root_fresh_ = true;
  const bool solved = threads_ > 1 && P * static_cast<double>(T_) >= min_parallel_budget_
                          ? search_parallel(qp, start, ring, first, P)
                          : try_prefix(qp, ring, first, 0, P);
  root_fresh_ = false;
  return solved;
}

void Searcher::adopt(const Searcher& o) {
  m_.code = o.m_.code;
  m_.a_frozen = o.m_.a_frozen;
  m_.a_last = o.m_.a_last;
  m_.discovered = o.m_.discovered;
  m_.running_start = o.m_.running_start;
  bool same_tasks = tasks_.size() <= o.tasks_.size();
  for (size_t k = 0; same_tasks && k < tasks_.size(); ++k)
    same_tasks =
        tasks_[k].family == o.tasks_[k].family && tasks_[k].instance == o.tasks_[k].instance;
  if (!same_tasks) tapes_.clear();
  tasks_ = o.tasks_;
  tapes_.resize(tasks_.size());
  T_ = o.T_;
  solved_results_.assign(tasks_.size(), nlohmann::json());
}

void Searcher::run_job(Parallel& par, size_t index, const ParallelJob& job) {
  replay_ = job.path.data();
  replay_len_ = job.path.size();
  replay_batch_ = &job.batch;
  job_par_ = &par;
  job_index_ = index;
  job_stats_ = {};
  stopped_ = false;
  const Addr frozen = m_.a_frozen;
  prepare_ring(par.ring);
  rings_[0] = par.ring;
  const bool done = try_rec(par.root, 0, rings_[0].data(), par.ring.size(), par.first, 0, par.P);
  Parallel::Result r;
  r.finished = !stopped_;
  r.stats = job_stats_;
  if (done) {
    r.solved = true;
    r.solution.assign(m_.code.begin() + par.root + 1, m_.code.begin() + m_.a_frozen + 1);
    r.results = solved_results_;
    m_.a_frozen = frozen;
    solved_results_.assign(tasks_.size(), nlohmann::json());
  }
  replay_ = nullptr;
  replay_len_ = 0;
  replay_batch_ = nullptr;
  job_par_ = nullptr;
  stopped_ = false;
  {
    std::lock_guard<std::mutex> lk(par.mu);
    par.results[index] = std::move(r);
    ++par.finished;
    if (done && index < par.first_solved.load()) par.first_solved.store(index);
  }
  par.done_cv.notify_all();
}

bool Searcher::search_parallel(Addr qp, Addr start, const std::vector<size_t>& ring, size_t first,
                               double P) {
  Parallel par;
  par.root = qp;
  par.ring = ring;
  par.first = first;
  par.P = P;
  par.split = P * split_fraction_;
  while (workers_.size() < static_cast<size_t>(threads_))
    workers_.push_back(std::make_unique<Searcher>(x_));
  for (auto& w : workers_) {
    w->adopt(*this);
    for (size_t k : ring) w->init_tape(k, start);
    w->m_.running_start = start;
    w->solved_ring_ = ring;
    w->continue_root_ = continue_root_;
    w->root_fresh_ = true;  // every job undoes all it did: its root starts on the initial tapes
  }
  std::vector<std::thread> threads;
  for (auto& w : workers_) {
    Searcher* ws = w.get();
    threads.emplace_back([ws, &par] {
      for (;;) {
        size_t i;
        const Parallel::Job*
            job;  // stays valid while more are pushed (a deque), but is looked up under the lock
        {
          std::unique_lock<std::mutex> lk(par.mu);
          par.work_cv.wait(lk,
                           [&] { return par.next < par.jobs.size() || !par.emitting || par.stop; });
          if (par.next >= par.jobs.size() || par.stop) return;
          i = par.next++;
          job = &par.jobs[i];
        }
        if (job_cancelled(par, i)) {
          std::lock_guard<std::mutex> lk(par.mu);
          ++par.finished;
          continue;
        }
        try {
          ws->run_job(par, i, *job);
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lk(par.mu);
          if (par.error.empty()) par.error = e.what();
          par.stop = true;
          ++par.finished;
        }
        par.done_cv.notify_all();
      }
    });
  }

  // the top of the tree, here; the subtrees in the workers
  par_ = &par;
  cut_ = false;
  bool own = false;
  std::string error;
  try {
    own = try_prefix(qp, ring, first, 0, P);
  } catch (const std::exception& e) {
    error = e.what();
  }
  const SearchStats own_end = stats_;
  par_ = nullptr;
  cut_ = false;
  {
    std::unique_lock<std::mutex> lk(par.mu);
    par.emitting = false;
    if (!error.empty() || stopped_) par.stop = true;
    par.work_cv.notify_all();
    // wait for the jobs, reporting progress meanwhile
    while (par.finished < par.jobs.size() && !par.stop) {
      par.done_cv.wait_for(lk, std::chrono::milliseconds(200));
      if (stop_requested_) {
        stopped_ = true;
        par.stop = true;
      }
      if (observer_ && current_ && !par.stop) {
        SearchStats so_far = own_end;
        for (const Parallel::Result& r : par.results) so_far = so_far + r.stats;
        lk.unlock();
        observer_->progress(*current_, T_, so_far - task_base_);
        lk.lock();
      }
    }
  }
  par.work_cv.notify_all();
  for (std::thread& th : threads) th.join();
  if (error.empty()) error = par.error;
  if (!error.empty()) throw Error(error);
  if (stopped_) return false;

  // merge: the sequential search's outcome and counters
  const size_t j = par.first_solved.load();
  SearchStats total = j == SIZE_MAX ? own_end : par.jobs[j].before;
  for (size_t i = 0; i < par.jobs.size() && i <= j; ++i) {
    if (!par.results[i].finished)
      throw Error("parallel search: a job before the solution did not finish");
    total = total + par.results[i].stats;
  }
  stats_ = total;
  if (j == SIZE_MAX) return own;
  const Parallel::Result& r = par.results[j];
  ++solutions_from_jobs_;
  for (size_t i = 0; i < r.solution.size(); ++i)
    m_.set_code(qp + 1 + static_cast<Addr>(i), r.solution[i]);
  m_.a_frozen = qp + static_cast<Addr>(r.solution.size());
  for (size_t k : ring) solved_results_[k] = r.results[k];
  return true;
}

TaskResult Searcher::solve_next() {
  TaskResult res;
  const size_t newest = next_;
  res.index = newest + 1;
  res.task = tasks_[newest];
  const TaskFamily& fam = x_.families[res.task.family];
  res.name = fam.domain->name() + " n=" + std::to_string(res.task.instance);
  current_ = &res;
  in_task_ = true;
  const auto wall0 = std::chrono::steady_clock::now();
  int first_phase = 1;
  if (resume_phase_ > 0) {
    // restore() set stats_ and task_base_; continue where the checkpoint left the task
    first_phase = resume_phase_;
    task_wall0_ = task_wall_;  // restore() set it from the checkpoint
    resume_phase_ = 0;
  } else {
    task_base_ = stats_;
    task_skipped_base_ = skipped_;
    task_wall0_ = 0;
    phase_ = 1;
    if (observer_) observer_->task_started(res);
  }
  const bool incremental = x_.search.incremental;

  // the fresh search's ring: the family's tasks so far, or only the newest (docs/search.md, "Rings
  // and variants")
  std::vector<size_t> ring;
  if (x_.search.variant == Variant::UNIVERSAL) {
    for (size_t k = 0; k <= newest; ++k)
      if (tasks_[k].family == res.task.family) ring.push_back(k);
  } else {
    ring.push_back(newest);
  }
  solved_results_.assign(tasks_.size(), nlohmann::json());

  const Addr frozen_before = m_.a_frozen;
  const Addr fresh_qp = incremental ? m_.a_frozen : lsearch_base_;
  bool solved = false;
  auto wall_now = [&] {
    return task_wall0_ +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  };
  for (int phase = first_phase; phase <= x_.search.max_phase && !solved && !stopped_; ++phase) {
    phase_ = phase;
    stats_at_phase_ = stats_;
    skipped_at_phase_ = skipped_;
    T_ = Time{1} << phase;
    res.T = T_;
    if (incremental && (!m_.discovered.empty() || x_.search.prolong_before_first)) {
      // half of the budget: the most recent program and its prolongations, on the newest task
      if (search_phase(m_.a_frozen, m_.a_last, {newest}, 0, 0.5)) {
        res.search = "prolongation";
        solved = true;
        break;
      }
    }
    // the other half: fresh programs, if the ring's tapes can be initialised within T (A6)
    if (static_cast<Time>(ring.size()) <= T_) {
      const Addr a = fresh_qp + 1;
      if (search_phase(fresh_qp, a, ring, ring.size() - 1, incremental ? 0.5 : 1.0)) {
        res.search = "fresh";
        if (incremental) m_.a_last = a;
        solved = true;
        break;
      }
    }
    if (stopped_) break;
    phase_ = phase + 1;
    res.wall_s = task_wall_ = wall_now();
    if (observer_) observer_->phase_finished(res, T_, stats_ - task_base_);
  }

  res.solved = solved;
  if (stopped_ && !solved) {
    // nothing of the unfinished phase is kept: state() still describes its start
    res.stopped = true;
    stats_ = stats_at_phase_;
    skipped_ = skipped_at_phase_;
    current_ = nullptr;
    return res;
  }
  if (solved) {
    const Addr start = incremental ? m_.a_last : fresh_qp + 1;
    const Addr new_from = incremental ? frozen_before + 1 : start;
    for (Addr a = new_from; a <= m_.a_frozen; ++a) res.new_tokens.push_back(m_.code[a]);
    for (Addr a = start; a <= m_.a_frozen; ++a) res.program.push_back(m_.code[a]);
    res.start = start;
    res.results = solved_results_[newest];
    if (incremental) {
      m_.code.resize(static_cast<size_t>(m_.a_frozen) + 1);
      m_.record_solution(m_.a_last);
    } else {
      m_.a_frozen = lsearch_base_;  // the baseline keeps nothing
      m_.code.resize(static_cast<size_t>(lsearch_base_) + 1);
    }
    ++next_;
    // an adaptive family sets its next task from this one's result
    const TaskFamily& f = x_.families[res.task.family];
    if (next_ == tasks_.size() && f.domain->adaptive()) {
      const int64_t n = f.domain->next_instance(res.task.instance, res.results);
      if (n > 0 && n <= f.last) {
        tasks_.push_back({res.task.family, n});
        tapes_.resize(tasks_.size());
      }
    }
  } else {
    failed_ = true;
  }
  res.stats = stats_ - task_base_;
  res.work = task_work();
  res.wall_s = wall_now();
  current_ = nullptr;
  in_task_ = false;
  if (observer_) observer_->task_finished(res);
  return res;
}

}  // namespace oops

namespace oops {

Work Searcher::task_work() const {
  const SearchStats counted = stats_ - task_base_;
  return Work::counted(counted) - (skipped_ - task_skipped_base_);
}

SearchState Searcher::state() const {
  SearchState st;
  put_frozen(m_, st);
  st.tasks = tasks_;
  st.next = next_;
  st.stats = stats_;
  st.in_task = in_task_;
  if (in_task_) {
    st.next_phase = phase_;
    st.task_stats = stats_ - task_base_;
    st.task_work = task_work();
    st.task_wall_s = task_wall_;
  }
  return st;
}

void Searcher::restore(const SearchState& st) {
  // A checkpoint may come from another version or another person: every field is checked
  // against the experiment before anything is restored (a bad one would crash or mislead the run).
  auto bad = [](const std::string& why) { throw Error("checkpoint: " + why); };
  if (st.a_frozen != static_cast<Addr>(st.code.size()) || st.a_frozen < lsearch_base_)
    bad("the frozen code does not match a_frozen");
  for (Token z : st.code)
    if (!m_.lang.valid(z)) bad("code holds a value that is no token");
  for (Addr a = 1; a <= lsearch_base_; ++a)
    if (st.code[static_cast<size_t>(a - 1)] != m_.code[static_cast<size_t>(a)])
      bad("the declared code differs from the experiment's");
  // discovered programs: in order, each inside the frozen code after the declared part
  Addr after = lsearch_base_;
  for (const Program& p : st.discovered) {
    if (p.start <= after || p.end < p.start || p.end > st.a_frozen)
      bad("a discovered program lies outside the frozen code or out of order");
    after = p.end;
  }
  const bool a_last_ok =
      st.discovered.empty()
          ? st.a_last == lsearch_base_ + 1  // none found yet: the first free address
          : std::any_of(st.discovered.begin(), st.discovered.end(),
                        [&](const Program& p) { return p.start == st.a_last; });
  if (!a_last_ok) bad("a_last is no program's start");
  if (st.next > st.tasks.size()) bad("the next task lies beyond the task list");
  if (st.next_phase < 1 || st.next_phase > 62) bad("the next phase is out of range");
  for (const Task& t : st.tasks) {
    if (t.family >= x_.families.size()) bad("task of an unknown family");
    try {
      x_.families[t.family].domain->check_instance(t.instance);
    } catch (const Error& e) {
      bad("task instance " + std::to_string(t.instance) + ": " + e.what());
    }
  }
  const SearchStats& a = st.stats;
  const SearchStats& b = st.task_stats;
  bool exceeds = a.time_units < 0 || b.time_units < 0;
  SearchStats::fields([&](const char*, auto all, auto task) { exceeds = exceeds || task > all; }, a,
                      b);
  if (exceeds) bad("the task's counters exceed the run's");
  if (st.task_work.instructions > b.instructions || st.task_work.time_units > b.time_units ||
      st.task_work.time_units < 0)
    bad("the task's work exceeds its counters");
  m_.code.assign(1, 0);
  m_.code.insert(m_.code.end(), st.code.begin(), st.code.end());
  m_.a_frozen = st.a_frozen;
  m_.a_last = st.a_last;
  m_.discovered = st.discovered;
  tasks_ = st.tasks;
  tapes_.clear();
  tapes_.resize(tasks_.size());
  workers_.clear();
  next_ = st.next;
  stats_ = st.stats;
  root_ = {};
  failed_ = false;
  stopped_ = false;
  resume_phase_ = 0;
  if (st.in_task) {
    resume_phase_ = st.next_phase;
    task_base_ = stats_ - st.task_stats;
    // the task's work so far stands as what it skipped (a resumed root run starts afresh)
    skipped_ = Work::counted(st.task_stats) - st.task_work;
    task_skipped_base_ = {};
    task_wall_ = st.task_wall_s;
  }
}

}  // namespace oops
