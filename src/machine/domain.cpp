#include "machine/domain.hpp"

namespace oops {

const char* goal_timing_name(GoalTiming g) {
  return g == GoalTiming::AT_END ? "at_end" : "after_every_instruction";
}

std::shared_ptr<const Domain> Domain::configure(const nlohmann::json& options,
                                                const std::string& /*experiment_dir*/) const {
  if (options.is_null() || options.empty()) return nullptr;
  throw Error("domain '" + name() + "' takes no options");
}

const Domain* find_domain(const DomainList& domains, const std::string& name) {
  for (const Domain* d : domains)
    if (d->name() == name) return d;
  return nullptr;
}

std::vector<DomainInstruction> domain_instructions(const DomainList& domains) {
  std::vector<DomainInstruction> all;
  for (const Domain* d : domains)
    for (DomainInstruction& i : d->instructions()) all.push_back(std::move(i));
  return all;
}

Tape make_task_tape(const Limits& limits, int32_t max_token, const Domain* domain, int64_t n) {
  Tape tp(limits, max_token, domain->state_cells(n));
  tp.domain = domain;
  tp.instance = n;
  tp.world = domain->make_world(n);
  return tp;
}

void init_task_tape(Tape& tp, Addr ip, const std::vector<Value>& pattern) {
  tp.reset(ip, pattern);
  tp.domain->init(tp, tp.instance);
}

}  // namespace oops
