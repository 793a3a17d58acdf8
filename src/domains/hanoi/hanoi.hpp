#pragma once

#include "machine/domain.hpp"

namespace oops {

// Towers of Hanoi (docs/semantics.md, "Towers of Hanoi"). Domain cells: for each peg 1..3 a top
// pointer and n disk slots (the paper's n+1 cells per peg), then the move counter.
class Hanoi final : public Domain {
 public:
  static const Hanoi& instance();
  Hanoi();
  std::string name() const override { return "hanoi"; }
  std::vector<DomainInstruction> instructions() const override;
  void check_instance(int64_t n) const override;
  int64_t state_cells(int64_t n) const override { return 3 * (n + 1) + 1; }
  void init(Tape& tp, int64_t n) const override;
  bool solved(const Tape& tp, Time* cost) const override;
  // a state goal: the task is solved the moment the tape shows it
  GoalTiming goal_timing() const override { return GoalTiming::AFTER_EVERY_INSTRUCTION; }
  nlohmann::json results(const Tape& tp) const override;

  // cell of peg p's top pointer (p = 1..3), of its k-th disk slot, and of the move counter
  static int64_t top(const Tape& tp, int64_t p) { return (p - 1) * (tp.instance + 1); }
  static int64_t slot(const Tape& tp, int64_t p, int64_t k) { return top(tp, p) + k; }
  static int64_t moves(const Tape& tp) { return 3 * (tp.instance + 1); }
};

}  // namespace oops
