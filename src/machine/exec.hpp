// Exec: the interpreter's view of one running step, as given to domain instructions. Every write
// goes through the undo log; charge() applies the pre-charge rule (spec §4.5).
#pragma once

#include "lang/language.hpp"
#include "machine/model.hpp"
#include "machine/tape.hpp"

namespace oops {

class Exec {
 public:
  Exec(const Model& m, Tape& tp, UndoLog& log, Time& t, Time limit)
      : model(m), tape(tp), log(log), t(t), limit(limit) {}

  const Model& model;
  Tape& tape;
  UndoLog& log;
  Time& t;
  Time limit;
  const char* reason = nullptr;  // why the instruction halted

  Value dp() const { return tape.dp(); }
  Value ds(int64_t k) const { return tape.ds(k); }
  void set_ds(int64_t k, Value v) { log.set(tape.cells()[tape.ds0() + k], v); }
  void set_dp(Value v) { log.set(tape.cells()[Tape::DP], v); }
  Value dom(int64_t k) const { return tape.get(tape.dom0() + k); }
  void set_dom(int64_t k, Value v) { log.set(tape.cells()[tape.dom0() + k], v); }
  Value base() const { return tape.base(); }
  // Pre-charges c units: false (and nothing charged) if that would exceed the prefix's budget.
  bool charge(Time c) {
    if (c > limit - t) return false;
    t += c;
    return true;
  }
  Time budget_left() const { return limit - t; }
  Flow halt(const char* why) {
    reason = why;
    return Flow::HALT;
  }
};

}  // namespace oops
