#include "search/search.hpp"

#include <algorithm>

#include "search/mpi.hpp"
#include "search/threads.hpp"

namespace oops {

SearchState state_after(const Experiment& x, const std::vector<std::string>& found) {
  Model m(x.language(), x.limits);
  std::vector<std::vector<Token>> programs;
  for (const std::string& p : found) programs.push_back(m.lang.parse(p));
  m.setup_programs(programs, {});
  SearchState st;
  st.frozen = m.frozen();
  st.tasks = x.tasks();
  return st;
}

Searcher::Searcher(const Experiment& x, SearchObserver* observer)
    : x_(x), observer_(observer), try_(x) {
  try_.set_monitor(this);
  lsearch_base_ = try_.model().a_frozen;
  make_backend();
}

Searcher::~Searcher() = default;

void Searcher::make_backend() {
  const Parallelism& p = parallelism_;
  if (p.cluster && p.cluster->several())
    backend_ = p.cluster->backend(x_, p.threads, p.split_fraction, p.split_budget);
  else if (p.simulated_workers > 0)
    backend_ = std::make_unique<ThreadBackend>(x_, p.simulated_workers, p.split_fraction,
                                               p.split_budget, true);
  else if (p.threads > 1)
    backend_ = std::make_unique<ThreadBackend>(x_, p.threads, p.split_fraction, p.split_budget);
  else
    backend_ = std::make_unique<SequentialBackend>();
  backend_->set_job_log(job_log_);
  try_.set_root_ahead(nullptr);
  ahead_.reset();
  if (p.root_ahead && p.threads > 1 && p.simulated_workers == 0 && x_.search.incremental) {
    ahead_ = std::make_unique<RootAhead>(x_);
    try_.set_root_ahead(ahead_.get());
  }
}

void Searcher::aim_ahead(size_t next) {
  if (!ahead_) return;
  const Model& m = try_.model();
  const std::vector<Task>& tasks = try_.tasks();
  // the next task's prolongation half: a root run of one tape (Try::root_continuable), if the
  // current task is solved by the most recent program as it stands
  const bool prolongs = !m.discovered.empty() || x_.search.prolong_before_first;
  if (prolongs && next < tasks.size() && task_end(next) == next + 1 && try_.continues_root() &&
      x_.families[tasks[next].family].domain->continuable())
    ahead_->aim(next, tasks[next], m.a_last, m.frozen(), try_.T());
  else
    ahead_->pause();
}

void Searcher::set_job_log(JobLog log) {
  job_log_ = std::move(log);
  backend_->set_job_log(job_log_);
}

void Searcher::set_parallelism(const Parallelism& p) {
  parallelism_ = p;
  parallelism_.threads = std::max(1, p.threads);
  parallelism_.simulated_workers = std::max(0, p.simulated_workers);
  make_backend();
}

void Searcher::progress(const SearchStats& stats) {
  if (observer_ && current_) observer_->progress(*current_, try_.T(), stats - task_base_);
}

bool Searcher::search_phase(Addr qp, Addr start, const std::vector<size_t>& ring, size_t first,
                            double P) {
  const HalfPhase h{qp, start, ring, first, P};
  try_.begin_half(h);
  const bool solved = backend_->search(try_, h, *this);
  try_.end_half();
  return solved;
}

size_t Searcher::task_end(size_t first) const {
  const Task& t = try_.tasks()[first];
  return first + x_.families[t.family].domain->tapes(t.instance).size();
}

size_t Searcher::tasks_done() const {
  size_t n = 0;
  for (size_t k = 0; k < next_ && k < try_.tasks().size(); k = task_end(k)) ++n;
  return n;
}

size_t Searcher::task_count() const {
  size_t n = 0;
  for (size_t k = 0; k < try_.tasks().size(); k = task_end(k)) ++n;
  return n;
}

TaskResult Searcher::solve_next() {
  Model& m = try_.model();
  TaskResult res;
  const size_t newest = next_, end = task_end(newest);  // the task's tapes: newest..end-1
  res.index = tasks_done() + 1;
  res.task = try_.tasks()[newest];
  const TaskFamily& fam = x_.families[res.task.family];
  res.name = fam.domain->name() + " " + fam.domain->instance_label(res.task.instance);
  res.description = fam.domain->instance_description(res.task.instance);
  res.tapes = end - newest;
  current_ = &res;
  in_task_ = true;
  const auto wall0 = std::chrono::steady_clock::now();
  int first_phase = 1;
  if (resume_phase_ > 0) {
    // restore() set the counters and task_base_; continue where the checkpoint left the task
    first_phase = resume_phase_;
    task_wall0_ = task_wall_;  // restore() set it from the checkpoint
    resume_phase_ = 0;
  } else {
    task_base_ = try_.stats();
    task_skipped_base_ = try_.skipped();
    task_wall0_ = 0;
    phase_ = 1;
    if (observer_) observer_->task_started(res);
  }
  const bool incremental = x_.search.incremental;

  // The prolongation half runs on the task's own tapes; the fresh half's ring adds, in the
  // universal variant, the tapes of the family's earlier tasks unless they are separate problems
  // (docs/search.md, "Rings and variants"). Either starts with the task's first tape.
  std::vector<size_t> own, ring;
  for (size_t k = newest; k < end; ++k) own.push_back(k);
  if (x_.search.variant == Variant::UNIVERSAL && !fam.domain->separate_instances())
    for (size_t k = 0; k < newest; ++k)
      if (try_.tasks()[k].family == res.task.family) ring.push_back(k);
  const size_t ring_first = ring.size();
  ring.insert(ring.end(), own.begin(), own.end());
  try_.solved_results().assign(try_.tasks().size(), nlohmann::json());

  const Addr frozen_before = m.a_frozen;
  const Addr fresh_qp = incremental ? m.a_frozen : lsearch_base_;
  bool solved = false;
  auto wall_now = [&] {
    return task_wall0_ +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  };
  const int max_phase = fam.max_phase > 0 ? fam.max_phase : x_.search.max_phase;
  for (int phase = first_phase; phase <= max_phase && !solved && !try_.stopped(); ++phase) {
    phase_ = phase;
    stats_at_phase_ = try_.stats();
    skipped_at_phase_ = try_.skipped();
    try_.set_T(Time{1} << phase);
    res.T = try_.T();
    aim_ahead(end);
    if (incremental && (!m.discovered.empty() || x_.search.prolong_before_first)) {
      // half of the budget: the most recent program and its prolongations, on the newest task
      if (search_phase(m.a_frozen, m.a_last, own, 0, 0.5)) {
        res.search = "prolongation";
        solved = true;
        break;
      }
    }
    // the other half: fresh programs, if the ring's tapes can be initialised within T (A6)
    if (static_cast<Time>(ring.size()) <= try_.T()) {
      const Addr a = fresh_qp + 1;
      if (search_phase(fresh_qp, a, ring, ring_first, incremental ? 0.5 : 1.0)) {
        res.search = "fresh";
        if (incremental) m.a_last = a;
        solved = true;
        break;
      }
    }
    if (try_.stopped()) break;
    phase_ = phase + 1;
    res.wall_s = task_wall_ = wall_now();
    if (observer_) observer_->phase_finished(res, try_.T(), try_.stats() - task_base_);
  }

  res.solved = solved;
  if (try_.stopped() && !solved) {
    // nothing of the unfinished phase is kept: state() still describes its start
    res.stopped = true;
    try_.stats() = stats_at_phase_;
    try_.skipped() = skipped_at_phase_;
    current_ = nullptr;
    return res;
  }
  if (solved) {
    const Addr start = incremental ? m.a_last : fresh_qp + 1;
    const Addr new_from = incremental ? frozen_before + 1 : start;
    for (Addr a = new_from; a <= m.a_frozen; ++a) res.new_tokens.push_back(m.code[a]);
    for (Addr a = start; a <= m.a_frozen; ++a) res.program.push_back(m.code[a]);
    res.start = start;
    // the tapes' results: one tape's as it is, several as a list in tape order
    if (own.size() == 1) {
      res.results = try_.solved_results()[newest];
    } else {
      res.results = nlohmann::json::array();
      for (size_t k : own) res.results.push_back(try_.solved_results()[k]);
    }
    if (incremental) {
      m.code.resize(static_cast<size_t>(m.a_frozen) + 1);
      m.record_solution(m.a_last);
      run_held_out(res);
    } else {
      run_held_out(res);
      m.a_frozen = lsearch_base_;  // the baseline keeps nothing
      m.code.resize(static_cast<size_t>(lsearch_base_) + 1);
    }
    next_ = end;
    // an adaptive family sets its next task from this one's result
    if (next_ == try_.tasks().size() && fam.domain->adaptive()) {
      const int64_t n = fam.domain->next_instance(res.task.instance, res.results);
      if (n > 0 && n <= fam.last)
        for (int64_t tape : fam.domain->tapes(n)) try_.add_task({res.task.family, n, tape});
    }
  } else if (x_.search.next_task_when_unsolved && end < try_.tasks().size()) {
    next_ = end;  // the task given up is reported so; the search goes on with the next one
  } else {
    failed_ = true;
  }
  // separate problems are in no later ring: their tapes go (a run of hundreds keeps one's)
  if (fam.domain->separate_instances())
    for (size_t k : own) try_.drop_tape(k);
  res.stats = try_.stats() - task_base_;
  res.work = task_work();
  res.wall_s = wall_now();
  current_ = nullptr;
  in_task_ = false;
  if (observer_) observer_->task_finished(res);
  return res;
}

}  // namespace oops

namespace oops {

void Searcher::run_held_out(TaskResult& res) const {
  const TaskFamily& f = x_.families[res.task.family];
  const std::vector<int64_t> held = f.domain->held_out(res.task.instance);
  // a function's solution is also run whole on its own tapes: a program that reads its own code
  // (getq) saw in the search only the tokens generated so far (docs/semantics.md, "Goal tests")
  const bool function = f.domain->goal_timing() == GoalTiming::AT_END;
  if (held.empty() && !function) return;
  Model m = try_.model();  // the solution frozen, run from its start as oops exec runs it
  m.running_start = res.start;
  const std::vector<Value> pattern = x_.initial_pattern(m.lang, res.task.family);
  const auto solved_on = [&](const std::vector<int64_t>& tapes) {
    size_t passed = 0;
    for (int64_t n : tapes) {
      Tape tp = make_task_tape(x_.limits, m.lang.max_token(), f.domain, n);
      tp.world = f.domain->make_world(n);
      init_task_tape(tp, res.start, pattern);
      UndoLog log;
      log.next_epoch();
      Time t = 0;
      uint64_t steps = 0;
      passed += run(m, m.a_frozen, tp, log, t, res.T, INT64_MAX, steps).stop == Stop::SOLVED;
    }
    return passed;
  };
  res.held_out_passed = solved_on(held);
  res.held_out_total = held.size();
  if (function) res.whole_failed = res.tapes - solved_on(f.domain->tapes(res.task.instance));
}

Work Searcher::task_work() const {
  return Work::counted(try_.stats() - task_base_) - (try_.skipped() - task_skipped_base_);
}

SearchState Searcher::state() const {
  SearchState st;
  st.frozen = try_.model().frozen();
  st.tasks = try_.tasks();
  st.next = next_;
  st.stats = try_.stats();
  // restored and not yet resumed (resume writes a checkpoint before it searches): the task stands
  // where the restored checkpoint left it, not at its start
  st.in_task = in_task_ || resume_phase_ > 0;
  if (st.in_task) {
    st.next_phase = in_task_ ? phase_ : resume_phase_;
    st.task_stats = try_.stats() - task_base_;
    st.task_work = task_work();
    st.task_wall_s = task_wall_;
  }
  return st;
}

void Searcher::restore(const SearchState& st) {
  Model& m = try_.model();
  // A checkpoint may come from another version or another person: every field is checked
  // against the experiment before anything is restored (a bad one would crash or mislead the run).
  auto bad = [](const std::string& why) { throw Error("checkpoint: " + why); };
  const FrozenCode& frozen = st.frozen;
  if (frozen.a_frozen() < lsearch_base_) bad("the frozen code is shorter than the declared code");
  for (Token z : frozen.code)
    if (!m.lang.valid(z)) bad("code holds a value that is no token");
  for (Addr a = 1; a <= lsearch_base_; ++a)
    if (frozen.code[static_cast<size_t>(a - 1)] != m.code[static_cast<size_t>(a)])
      bad("the declared code differs from the experiment's");
  // discovered programs: in order, each inside the frozen code after the declared part
  Addr after = lsearch_base_;
  for (const Program& p : frozen.discovered) {
    if (p.start <= after || p.end < p.start || p.end > frozen.a_frozen())
      bad("a discovered program lies outside the frozen code or out of order");
    after = p.end;
  }
  const bool a_last_ok =
      frozen.discovered.empty()
          ? frozen.a_last == lsearch_base_ + 1  // none found yet: the first free address
          : std::any_of(frozen.discovered.begin(), frozen.discovered.end(),
                        [&](const Program& p) { return p.start == frozen.a_last; });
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
  // the experiment's own sequence: its tasks in order, then only what an adaptive last family
  // appends, inside that family's instances (a forged [0, 31] for symmetry's 1..30 was searched)
  const std::vector<Task> declared = x_.tasks();
  for (size_t k = 0; k < st.tasks.size(); ++k) {
    const Task& t = st.tasks[k];
    const TaskFamily& f = x_.families[t.family];
    const bool ok = k < declared.size()
                        ? t == declared[k]
                        : !declared.empty() && t.family == declared.back().family &&
                              f.domain->adaptive() && t.instance >= f.first &&
                              t.instance <= f.last && f.domain->tapes(t.instance).size() == 1 &&
                              t.tape == t.instance;
    if (!ok)
      bad("task " + std::to_string(k + 1) + " (instance " + std::to_string(t.instance) +
          ") is not the experiment's task " + std::to_string(k + 1));
  }
  // the next task begins where an earlier one ends, not among a task's tapes
  size_t boundary = 0;
  while (boundary < st.next)
    boundary +=
        x_.families[st.tasks[boundary].family].domain->tapes(st.tasks[boundary].instance).size();
  if (boundary != st.next) bad("the next task begins inside a task");
  if (st.tasks.size() < declared.size()) bad("the task list is shorter than the experiment's");
  const SearchStats& a = st.stats;
  const SearchStats& b = st.task_stats;
  // a run stays far below 2^62 time units (2^44 is days of search); counters beyond could
  // overflow as the resumed search adds to them
  if (a.time_units > Time{1} << 62) bad("the run's time units exceed 2^62");
  bool exceeds = a.time_units < 0 || b.time_units < 0;
  SearchStats::fields([&](const char*, auto all, auto task) { exceeds = exceeds || task > all; }, a,
                      b);
  if (exceeds) bad("the task's counters exceed the run's");
  if (st.task_work.instructions > b.instructions || st.task_work.time_units > b.time_units ||
      st.task_work.time_units < 0)
    bad("the task's work exceeds its counters");
  m.restore(frozen);
  try_.set_tasks(st.tasks);
  backend_->reset();
  next_ = st.next;
  try_.stats() = st.stats;
  try_.forget_root();
  failed_ = false;
  try_.set_stopped(false);
  resume_phase_ = 0;
  if (st.in_task) {
    resume_phase_ = st.next_phase;
    task_base_ = try_.stats() - st.task_stats;
    // the task's work so far stands as what it skipped (a resumed root run starts afresh)
    try_.skipped() = Work::counted(st.task_stats) - st.task_work;
    task_skipped_base_ = {};
    task_wall_ = st.task_wall_s;
  }
}

}  // namespace oops
