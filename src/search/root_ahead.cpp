#include "search/root_ahead.hpp"

#include <algorithm>
#include <bit>

#include "machine/domain.hpp"
#include "machine/interpreter.hpp"

namespace oops {

namespace {
// the cells all kept states of one run may hold together (16 bytes each: 64 MiB)
constexpr size_t kMaxKeptCells = size_t{1} << 22;
}  // namespace

// The thread's run: its own model, tape and log, set up for one identity (serial).
struct RootAhead::Run {
  uint64_t serial = 0;
  Model m;
  std::unique_ptr<Tape> tape;
  UndoLog log;
  Time t = 0;
  uint64_t steps = 0;
  RootState last;  // the latest state kept (where an interrupted run goes back to)
  explicit Run(const Experiment& x) : m(x.language(), x.limits) {}
};

RootAhead::RootAhead(const Experiment& x) : x_(x), thread_([this] { work(); }) {}

RootAhead::~RootAhead() {
  {
    const std::lock_guard lk(mu_);
    quit_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void RootAhead::aim(size_t task, const Task& which, Addr start, const FrozenCode& frozen,
                    Time limit) {
  {
    const std::lock_guard lk(mu_);
    const bool same = aim_.valid && aim_.task == task && aim_.which == which &&
                      aim_.start == start && aim_.frozen == frozen;
    if (!same) {
      kept_before_ = std::move(kept_);
      kept_.clear();
      aim_ = RootState{};
      aim_.valid = true;
      aim_.task = task;
      aim_.which = which;
      aim_.start = start;
      aim_.frozen = frozen;
      ++serial_;
      stuck_at_ = -1;
      finished_ = false;
    }
    limit_ = same ? std::max(limit_, limit) : limit;
    aimed_ = true;
  }
  wake_.notify_all();
}

void RootAhead::pause() {
  const std::lock_guard lk(mu_);
  aimed_ = false;
}

void RootAhead::set_driver_in_root(bool on) {
  {
    const std::lock_guard lk(mu_);
    driver_in_root_ = on;
  }
  if (on) wake_.notify_all();
}

bool RootAhead::runnable() const {
  return aimed_ && aim_.valid && !finished_ && limit_ > stuck_at_;
}

bool RootAhead::take(size_t task, const Task& which, Addr start, const Model& m, Time max_t,
                     uint64_t beyond, RootState& out) {
  const std::lock_guard lk(mu_);
  const RootState* best = nullptr;
  for (const std::vector<RootState>* kept : {&kept_, &kept_before_})
    for (const RootState& s : *kept)
      if (s.task == task && s.which == which && s.start == start && s.t <= max_t &&
          s.instructions > beyond && (!best || s.instructions > best->instructions) &&
          m.has_frozen(s.frozen))
        best = &s;
  if (!best) return false;
  out = *best;
  ++taken_;
  return true;
}

void RootAhead::wait_until_idle() {
  std::unique_lock lk(mu_);
  idle_.wait(lk, [&] { return !running_ && !(driver_in_root_ && runnable()); });
}

uint64_t RootAhead::states_taken() const {
  const std::lock_guard lk(mu_);
  return taken_;
}

void RootAhead::publish(Run& r) {
  RootState s = aim_;
  s.t = r.t;
  s.instructions = r.steps;
  s.keep_cells(r.log, 0, *r.tape);
  // one state per power of two of its time (the latest): a phase's budget finds one at least
  // half as far as the furthest it covers
  const auto bucket = [](Time t) { return std::bit_width(static_cast<uint64_t>(t)); };
  std::erase_if(kept_, [&](const RootState& k) { return bucket(k.t) == bucket(s.t); });
  r.last = s;
  kept_.push_back(std::move(s));
  // a run that writes many cells keeps fewer states: the earliest go first
  size_t kept_cells = 0;
  for (const RootState& k : kept_) kept_cells += k.cells.size();
  while (kept_cells > kMaxKeptCells && kept_.size() > 1) {
    const auto earliest =
        std::min_element(kept_.begin(), kept_.end(),
                         [](const RootState& a, const RootState& b) { return a.t < b.t; });
    kept_cells -= earliest->cells.size();
    kept_.erase(earliest);
  }
}

void RootAhead::work() {
  std::unique_lock lk(mu_);
  for (;;) {
    idle_.notify_all();
    wake_.wait(lk, [&] { return quit_ || (driver_in_root_ && runnable()); });
    if (quit_) return;
    running_ = true;
    const uint64_t serial = serial_;
    const Time limit = limit_;
    const RootState identity = run_ && run_->serial == serial ? RootState{} : aim_;
    lk.unlock();
    bool stopped = false;  // solved, halted, requested, or no run possible
    Stop stop = Stop::STEPS;
    try {
      if (identity.valid) {
        // a new identity: the model and a fresh tape as the driver's Try sets them up
        run_ = std::make_unique<Run>(x_);
        Run& r = *run_;
        r.serial = serial;
        r.m.restore(identity.frozen);
        r.m.running_start = identity.start;
        const Task& w = identity.which;
        const TaskFamily& fam = x_.families[w.family];
        r.tape = std::make_unique<Tape>(
            make_task_tape(x_.limits, r.m.lang.max_token(), fam.domain, w.tape));
        init_task_tape(*r.tape, identity.start, x_.initial_pattern(r.m.lang, w.family));
        r.log.next_epoch();
        stopped = r.tape->world || !r.tape->domain || !r.tape->domain->continuable();
      }
      if (!stopped) {
        Run& r = *run_;
        stop = run(r.m, r.m.a_frozen, *r.tape, r.log, r.t, limit,
                   RootState::chunk_after(r.log.mark()), r.steps)
                   .stop;
      }
    } catch (...) {
      stopped = true;  // out of memory, say: the driver's own run meets it and says so
    }
    lk.lock();
    running_ = false;
    if (serial != serial_) continue;  // aimed elsewhere meanwhile: the chunk is not kept
    if (stopped || (stop != Stop::STEPS && stop != Stop::INTERRUPT)) {
      finished_ = true;
    } else if (stop == Stop::STEPS) {
      publish(*run_);
    } else {
      // interrupted inside a chunk, perhaps between an instruction and its goal test: back to the
      // last state kept, to go on from there once the limit grows
      Run& r = *run_;
      r.log.undo_to(0);
      r.log.next_epoch();  // the cells written again are logged again
      r.last.restore_cells(r.log, *r.tape);
      r.t = r.last.t;
      r.steps = r.last.instructions;
      stuck_at_ = limit;
    }
  }
}

}  // namespace oops
