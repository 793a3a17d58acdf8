#include "search/search.hpp"

#include <algorithm>
#include <cmath>

#include "domains/domain.hpp"

namespace oops {

Searcher::Searcher(const Experiment& x, SearchObserver* observer)
    : x_(x), observer_(observer), m_(x.language(), x.limits), tasks_(x.tasks()) {
  tapes_.resize(tasks_.size());
  for (size_t f = 0; f < x.families.size(); ++f) {
    patterns_.push_back(x.initial_pattern(m_.lang, f));
    const std::vector<Value>& p = patterns_.back();
    TokenLevels tl;
    for (Token z = 1; z < static_cast<Token>(p.size()); ++z)
      if (p[z] > 0 && std::find(tl.numerator.begin(), tl.numerator.end(), p[z]) == tl.numerator.end())
        tl.numerator.push_back(p[z]);
    std::sort(tl.numerator.rbegin(), tl.numerator.rend());
    for (size_t k = 0; k < tl.numerator.size(); ++k) {
      std::vector<std::pair<Token, int>> list;
      for (Token z = 1; z < static_cast<Token>(p.size()); ++z) {
        auto at = std::find(tl.numerator.begin(), tl.numerator.end(), p[z]);
        if (p[z] >= tl.numerator[k]) list.push_back({z, static_cast<int>(at - tl.numerator.begin())});
      }
      tl.at_least.push_back(std::move(list));
    }
    levels_.push_back(std::move(tl));
  }
  rings_.resize(64);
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

bool Searcher::try_prefix(Addr qp, const std::vector<size_t>& ring, size_t first, Time t, double P) {
  for (size_t k : ring) tape(k);
  rings_[0] = ring;
  return try_rec(qp, 0, first, t, P);
}

// Method 4.1. The ring of this invocation is rings_[depth]; a child gets a copy in
// rings_[depth + 1]. Between the loop and the final undo this invocation writes no tape cell
// (only q[qp+1]), so epoch stamps stand in for the paper's marks (spec §4.3 notes).
bool Searcher::try_rec(Addr qp, size_t depth, size_t pos, Time t, double P) {
  if (depth + 1 >= rings_.size()) rings_.resize(rings_.size() * 2);
  std::vector<size_t>& R = rings_[depth];
  ++stats_.try_calls;
  const size_t mark = log_.mark();
  log_.next_epoch();
  const Time limit = limit_of(P);
  const Time t0 = t;
  const uint64_t steps0 = stats_.instructions;
  bool done = false, request = false;

  // step 1: run the ring, one instruction per task in turn, until a request, a halt, an
  // interruption, or every task is solved
  while (!R.empty() && t <= limit) {
    Tape& tp = *tapes_[R[pos]];
    const RunResult res =
        run(m_, qp, tp, log_, t, limit, R.size() > 1 ? 1 : INT64_MAX, stats_.instructions);
    if (res.stop == Stop::STEPS) {
      pos = (pos + 1) % R.size();
      continue;
    }
    if (res.stop == Stop::SOLVED) {
      R.erase(R.begin() + static_cast<std::ptrdiff_t>(pos));
      if (R.empty()) {
        // every task is solved: freeze (the tapes still show the solved states; record them)
        done = true;
        m_.a_frozen = qp;
        for (size_t k : solved_ring_) solved_results_[k] = tapes_[k]->domain->results(*tapes_[k]);
        break;
      }
      if (pos == R.size()) pos = 0;
      continue;
    }
    request = res.stop == Stop::REQUEST;
    break;
  }
  if (stats_.instructions > steps0) ++stats_.tests;
  stats_.time_units += t - t0;
  if ((++progress_tick_ & 4095) == 0) {
    if (stop_requested_) stopped_ = true;
    if (observer_ && current_) observer_->progress(*current_, T_, stats_ - task_base_);
  }

  // step 3: the requesting task prices each token with its own current distribution
  if (stopped_) request = false;  // unwind: every level still restores its tapes
  const Tape* rt = request ? tapes_[R[pos]].get() : nullptr;  // unwind: every level still restores its tapes
  if (request && rt->get(Tape::CURP) == 0 && rt->get(Tape::BIASED) == 0 &&
      levels_[tasks_[R[pos]].family].numerator.size() <= kMaxLevels) {
    // the requesting task still has its initial distribution: only the precomputed list of
    // tokens whose numerator fits the budget is visited (same children, same order)
    const Tape& tp = *tapes_[R[pos]];
    const TokenLevels& tl = levels_[tasks_[R[pos]].family];
    const double sum = static_cast<double>(tp.denominator());
    double lp[kMaxLevels];
    int fit = -1;
    for (size_t k = 0; k < tl.numerator.size(); ++k) {
      lp[k] = P * (static_cast<double>(tl.numerator[k]) / sum);
      if (limit_of(lp[k]) < t) break;
      fit = static_cast<int>(k);
    }
    if (fit >= 0) {
      const auto& list = tl.at_least[static_cast<size_t>(fit)];
      for (size_t i = 0; i < list.size() && !done && !stopped_; ++i) {
        m_.set_code(qp + 1, list[i].first);
        rings_[depth + 1] = rings_[depth];
        done = try_rec(qp + 1, depth + 1, pos, t, lp[static_cast<size_t>(list[i].second)]);
      }
    }
  } else if (request) {
    const Tape& tp = *tapes_[R[pos]];
    const double sum = static_cast<double>(tp.denominator());
    // most tokens share a numerator, so the child's probability and whether it could execute
    // anything at all (spec A10) are computed once per distinct numerator
    Value last_num = 0;
    double pz = 0;
    bool fits = false;
    // children restore the pattern before they return, so it can be read in place
    const Cell* numerators = tp.cells() + tp.pat0(tp.get(Tape::CURP)) + 1;
    const Token max_token = m_.lang.max_token();
    for (Token z = 1; z <= max_token && !done && !stopped_; ++z) {
      const Value num = numerators[z].v;
      if (num <= 0) continue;  // also every unused token number
      if (num != last_num) {
        last_num = num;
        pz = P * (static_cast<double>(num) / sum);
        fits = limit_of(pz) >= t;
      }
      if (!fits) continue;
      m_.set_code(qp + 1, z);
      rings_[depth + 1] = rings_[depth];
      done = try_rec(qp + 1, depth + 1, pos, t, pz);
    }
  }

  // step 4: restore everything this invocation changed
  log_.undo_to(mark);
  return done;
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
    task_wall0_ = 0;
    phase_ = 1;
    if (observer_) observer_->task_started(res);
  }
  const bool incremental = x_.search.incremental;

  // the fresh search's ring: the family's tasks so far, or only the newest (spec §5.3, F2)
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
    return task_wall0_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  };
  for (int phase = first_phase; phase <= x_.search.max_phase && !solved && !stopped_; ++phase) {
    phase_ = phase;
    stats_at_phase_ = stats_;
    T_ = Time{1} << phase;
    res.T = T_;
    if (incremental) {
      // half of the budget: the most recent program and its prolongations, on the newest task
      init_tape(newest, m_.a_last);
      m_.running_start = m_.a_last;
      solved_ring_ = {newest};
      if (try_prefix(m_.a_frozen, {newest}, 0, 0, 0.5)) {
        res.search = "prolongation";
        solved = true;
        break;
      }
    }
    // the other half: fresh programs, if the ring's tapes can be initialised within T (A6)
    if (static_cast<Time>(ring.size()) <= T_) {
      const Addr a = fresh_qp + 1;
      for (size_t k : ring) init_tape(k, a);
      m_.running_start = a;
      solved_ring_ = ring;
      if (try_prefix(fresh_qp, ring, ring.size() - 1, 0, incremental ? 0.5 : 1.0)) {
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
  res.wall_s = wall_now();
  current_ = nullptr;
  in_task_ = false;
  if (observer_) observer_->task_finished(res);
  return res;
}

}  // namespace oops

namespace oops {

SearchState Searcher::state() const {
  SearchState st;
  st.code.assign(m_.code.begin() + 1, m_.code.begin() + m_.a_frozen + 1);
  st.a_frozen = m_.a_frozen;
  st.a_last = m_.a_last;
  st.discovered = m_.discovered;
  st.tasks = tasks_;
  st.next = next_;
  st.stats = stats_;
  st.in_task = in_task_;
  if (in_task_) {
    st.next_phase = phase_;
    st.task_stats = stats_ - task_base_;
    st.task_wall_s = task_wall_;
  }
  return st;
}

void Searcher::restore(const SearchState& st) {
  if (st.a_frozen != static_cast<Addr>(st.code.size()) || st.a_frozen < lsearch_base_ ||
      st.next > st.tasks.size() || st.next_phase < 1)
    throw Error("checkpoint: inconsistent search state");
  for (const Task& t : st.tasks)
    if (t.family >= x_.families.size()) throw Error("checkpoint: task of an unknown family");
  for (Token z : st.code)
    if (!m_.lang.valid(z)) throw Error("checkpoint: code holds a value that is no token");
  m_.code.assign(1, 0);
  m_.code.insert(m_.code.end(), st.code.begin(), st.code.end());
  m_.a_frozen = st.a_frozen;
  m_.a_last = st.a_last;
  m_.discovered = st.discovered;
  tasks_ = st.tasks;
  tapes_.clear();
  tapes_.resize(tasks_.size());
  next_ = st.next;
  stats_ = st.stats;
  failed_ = false;
  stopped_ = false;
  resume_phase_ = 0;
  if (st.in_task) {
    resume_phase_ = st.next_phase;
    task_base_ = stats_ - st.task_stats;
    task_wall_ = st.task_wall_s;
  }
}

}  // namespace oops
