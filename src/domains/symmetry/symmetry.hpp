#pragma once

#include "machine/domain.hpp"

namespace oops {

class Symmetry final : public Domain {
 public:
  static const Symmetry& instance();
  Symmetry();
  std::string name() const override { return "symmetry"; }
  std::vector<DomainInstruction> instructions() const override;
  void check_instance(int64_t n) const override;
  void init(Tape& tp, int64_t n) const override;
  bool solved(const Tape& tp, Time* cost) const override;
  // a state goal: the task is solved the moment the tape shows it
  GoalTiming goal_timing() const override { return GoalTiming::AFTER_EVERY_INSTRUCTION; }
  nlohmann::json results(const Tape& tp) const override;
};

}  // namespace oops
