// The registry: the built-in domains (symmetry, hanoi, snake, examples), the one place that lists
// them, and the experiment loader over them. Adding a domain is one line in registry.cpp. The
// layers below (machine, experiment, search) take domains as a DomainList; the run layer and the
// command line reach the plug-ins only through here.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "experiment/experiment.hpp"
#include "machine/domain.hpp"

namespace oops {

// Every registered domain, and the one called `name` (nullptr if none).
const DomainList& domains();
// Adds a domain made at run time (a domain written in Python: docs/python.md) to domains(), for
// the experiments loaded after it; it is kept for the life of the process. Throws Error if a
// domain of its name exists. Not while a search runs (the list is not locked).
void register_domain(std::shared_ptr<const Domain> d);
const Domain* find_domain(const std::string& name);
// The instructions of all registered domains (a language may name any of them; one executed on
// another domain's tape halts).
std::vector<DomainInstruction> all_domain_instructions();

// load_experiment and parse_experiment (experiment/experiment.hpp) with the registered domains.
Experiment load_experiment(const std::string& name_or_path);
Experiment parse_experiment(const std::string& toml_text, const std::string& source_name,
                            const std::string& dir = "");

}  // namespace oops
