// Exec: the interpreter's view of one running step, as given to domain instructions. Every write
// goes through the undo log; charge() applies the pre-charge rule (docs/semantics.md, "One
// instruction").
#pragma once

#include <atomic>

#include "lang/language.hpp"
#include "machine/model.hpp"
#include "machine/tape.hpp"

namespace oops {

// The stop flag of the search running on this thread (Try sets it while it runs), so that a long
// domain instruction, a robot's hold of many physics steps, ends early once the search is told to
// stop: whatever it does then is discarded with the rest of the stopped phase.
inline thread_local const std::atomic<bool>* t_search_stop = nullptr;

// Exec's accessors are inlined even into the interpreter loop, which inlines a domain's hot
// instructions (InlinedInstructions): each is a load or a logged store.
class Exec {
 public:
  Exec(const Model& m, Tape& tp, UndoLog& undo, Time& time, Time budget_end)
      : model(m),
        tape(tp),
        log(undo),
        t(time),
        limit(budget_end),
        cells_(tp.cells()),
        ds_(tp.ds_cells()),
        dom_(tp.dom_cells()) {}

  const Model& model;
  Tape& tape;
  UndoLog& log;
  Time& t;
  Time limit;
  const char* reason = nullptr;  // why the instruction halted

  [[gnu::always_inline]] Value dp() const { return cells_[Tape::DP].v; }
  [[gnu::always_inline]] Value ds(int64_t k) const { return ds_[k].v; }
  [[gnu::always_inline]] void set_ds(int64_t k, Value v) { log.set(ds_[k], v); }
  [[gnu::always_inline]] void set_dp(Value v) { log.set(cells_[Tape::DP], v); }
  [[gnu::always_inline]] Value dom(int64_t k) const { return dom_[k].v; }
  [[gnu::always_inline]] void set_dom(int64_t k, Value v) { log.set(dom_[k], v); }
  Value base() const { return tape.base(); }
  // Pre-charges c units: false (and nothing charged) if that would exceed the prefix's budget.
  [[gnu::always_inline]] bool charge(Time c) {
    if (c > limit - t) return false;
    t += c;
    return true;
  }
  [[gnu::always_inline]] Time budget_left() const { return limit - t; }
  // Whether the search this runs in has been told to stop (t_search_stop).
  bool stop_requested() const {
    return t_search_stop && t_search_stop->load(std::memory_order_relaxed);
  }
  [[gnu::always_inline]] Flow halt(const char* why) {
    reason = why;
    return Flow::HALT;
  }

 private:
  // the tape's cells, its ds[0] and its first domain cell (a tape never moves its cells)
  Cell* const cells_;
  Cell* const ds_;
  Cell* const dom_;
};

}  // namespace oops
