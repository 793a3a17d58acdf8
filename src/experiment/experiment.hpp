// An experiment file (TOML, experiments/*.toml): the language (instruction list, opcode layout,
// declared programs), capacities, search options, the task sequence and the published facts.
#pragma once

#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiment/paper.hpp"
#include "lang/language.hpp"
#include "machine/domain.hpp"
#include "machine/model.hpp"

namespace oops {

// A run of consecutive tasks of one domain: instances first..last, one task each (docs/search.md,
// "Rings and variants"). A task has one tape per Domain::tapes of its instance.
struct TaskFamily {
  const Domain* domain = nullptr;  // the registered domain, or `configured` if options were given
  std::shared_ptr<const Domain> configured;           // the domain set up by the family's options
  nlohmann::json options = nlohmann::json::object();  // the [[tasks]] entry's `options` table
  int64_t first = 1, last = 1;
  std::vector<std::string> boosts;  // tokens whose numerator starts at 1 + nQ (docs/semantics.md)
  int max_phase = 0;  // the family's tasks are given up beyond T = 2^max_phase (0: [search]'s)
};

// One tape of a task: the task is its family's instance, and a task with several tapes (an
// examples problem: one per training example) is several consecutive Tasks of the same family and
// instance. Every other domain's task is one tape, its instance.
struct Task {
  size_t family = 0;  // index into Experiment::families
  int64_t instance = 0;
  int64_t tape = 0;  // the instance the tape is set up for (Domain::tapes)
  Task() = default;
  Task(size_t f, int64_t n) : family(f), instance(n), tape(n) {}
  Task(size_t f, int64_t n, int64_t tape_instance) : family(f), instance(n), tape(tape_instance) {}
  bool operator==(const Task&) const = default;
  // whether this tape and `o` belong to the same task
  bool same_task(const Task& o) const { return family == o.family && instance == o.instance; }
};

enum class Variant {
  UNIVERSAL,  // fresh programs are tested on every task of the family so far (docs/search.md)
  NEWEST,     // fresh programs are tested on the newest task only (docs/search.md)
};

struct SearchOptions {
  Variant variant = Variant::UNIVERSAL;
  // false: the plain non-incremental LSEARCH baseline: every task is searched from scratch with
  // the whole budget, fresh programs only, and nothing is frozen (no reuse of solutions)
  bool incremental = true;
  int max_phase = 50;  // give up on a task once T would exceed 2^max_phase
  // [search] unsolved: a task given up ends the run ("stop", the papers'), or the search goes on
  // with the next task ("next_task": problems in sequence, where one left unsolved need not end
  // the others; it is reported as given up)
  bool next_task_when_unsolved = false;
  // Before any program is found there is no most recent one to prolong: false runs only the
  // fresh half (the first solution is fresh); true runs the prolongation half too, from the first
  // free address, where it coincides with the fresh half ([semantics] first_task).
  bool prolong_before_first = false;
};

struct Experiment {
  std::string name, description, path;
  std::string text;  // the TOML source, copied into each run directory
  std::string dir;   // the folder files named in domain options are relative to ("": the current)
  // the files the families' domains read (Domain::data_files), copied into each run directory
  std::vector<DataFile> data_files;
  std::vector<std::string> instructions;
  std::map<std::string, Token> pins;
  std::vector<std::string> declarations;
  Limits limits;
  // where each [limits] key the file sets was set ("FILE:LINE"), for messages about them
  std::map<std::string, std::string> limit_sources;
  Semantics semantics;  // [semantics]: the reconstruction's choices about instructions
  SearchOptions search;
  std::vector<TaskFamily> families;
  std::vector<PaperFact> paper;  // what the papers published about these tasks ([[paper]])
  // The domains the experiment was loaded with (the registry's, domains/registry.hpp): its
  // language has the instructions of all of them.
  DomainList known_domains;

  Language language() const;
  // The task sequence, one entry per tape (Task).
  std::vector<Task> tasks() const;
  // The initial token distribution of a family's tapes: index = token number, [0] unused.
  std::vector<Value> initial_pattern(const Language& lang, size_t family) const;
  // The family of `domain` (the last family if empty); throws if the experiment has none.
  size_t family_of(const std::string& domain) const;
};

// Loads an experiment by name (experiments/<name>.toml, searched in $OOPS_EXPERIMENTS,
// ./experiments and the source tree) or by path, its [[tasks]] naming domains of `domains`.
// Throws Error naming the file, line and key of any problem. Files that domain options name are
// relative to the experiment file's folder; parse_experiment takes that folder as `dir`. The
// registry (domains/registry.hpp) has the same two functions with the built-in domains.
Experiment load_experiment(const std::string& name_or_path, const DomainList& domains);
Experiment parse_experiment(const std::string& toml_text, const std::string& source_name,
                            const DomainList& domains, const std::string& dir = "");

}  // namespace oops
