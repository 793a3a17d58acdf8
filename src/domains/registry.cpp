// The registered domains: adding a domain is one line here.
#include "domains/registry.hpp"

#include "core/safe_text.hpp"
#include "domains/examples/examples.hpp"
#include "domains/hanoi/hanoi.hpp"
#include "domains/snake/snake.hpp"
#include "domains/symmetry/symmetry.hpp"

namespace oops {

namespace {

DomainList& registered() {
  static DomainList all = {&Symmetry::instance(), &Hanoi::instance(), &Snake::instance(),
                           &Snake::robot_instance(), &Examples::instance()};
  return all;
}

}  // namespace

const DomainList& domains() { return registered(); }

void register_domain(std::shared_ptr<const Domain> d) {
  static std::vector<std::shared_ptr<const Domain>> kept;  // domains() holds plain pointers
  if (!d) throw Error("register_domain: no domain");
  // the name stands in experiment files, run files and messages: one printable word
  if (d->name().empty() || has_control_character(d->name()) ||
      d->name().find_first_of(" \"'") != std::string::npos)
    throw Error("register_domain: '" + d->name() +
                "' is no domain name (one word without control characters or quotes)");
  if (find_domain(d->name()))
    throw Error("a domain called '" + d->name() + "' is registered already");
  kept.push_back(d);
  registered().push_back(d.get());
}

const Domain* find_domain(const std::string& name) { return find_domain(domains(), name); }

std::vector<DomainInstruction> all_domain_instructions() { return domain_instructions(domains()); }

Experiment load_experiment(const std::string& name_or_path) {
  return load_experiment(name_or_path, domains());
}

Experiment parse_experiment(const std::string& toml_text, const std::string& source_name,
                            const std::string& dir) {
  return parse_experiment(toml_text, source_name, domains(), dir);
}

}  // namespace oops
