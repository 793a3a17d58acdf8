// The domain plug-in interface (docs/domains.md). A domain contributes instructions, the
// initial contents of a task's tape, and the goal test with its cost. The core never names a peg.
// The interface sits in the machine layer, which runs the goal test after every step; the
// domains themselves are plug-ins in a layer of their own (src/domains/, above experiment and
// render): a new domain is one folder there and one line in src/domains/registry.cpp.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lang/language.hpp"
#include "machine/interpreter.hpp"
#include "machine/options.hpp"
#include "machine/tape.hpp"

namespace oops {

// A file a configured domain read (the examples domain's JSONL or CSV), by its path relative to
// the experiment file's folder, with its contents: a run directory keeps a copy at that path
// beside its experiment.toml, so that resume, show and report load the same data.
struct DataFile {
  std::string path;
  std::string text;
};

// When a domain's goal test is asked (docs/semantics.md, "Goal tests"). A *state* goal (the
// papers' 1^n2^n, Hanoi, the snake's walk) holds of the tape at some moment: it is tested after
// every instruction, and the first moment it holds solves the task. A *function*'s answer (the
// examples domain: outputs from inputs) is what the program leaves when it ends, when it asks for
// the token after its last one or returns from its main program: tested there only, so that a
// program that passes through the expected value, or counts until the test stops it, solves
// nothing.
enum class GoalTiming { AFTER_EVERY_INSTRUCTION, AT_END };
const char* goal_timing_name(GoalTiming g);

class Domain {
 public:
  virtual ~Domain() = default;
  virtual std::string name() const = 0;
  // A copy of this domain set up by the `options` table of an experiment's [[tasks]] entry (e.g.
  // which robot model to load), or nullptr to use this one as it is. Throws Error on an unknown or
  // bad option. A file an option names is relative to `experiment_dir`, the experiment file's
  // folder ("" is the current one). The default accepts no options.
  virtual std::shared_ptr<const Domain> configure(const nlohmann::json& options,
                                                  const std::string& experiment_dir) const;
  // The options configure() reads (OptionSchema::describe: `oops options DOMAIN`), with this
  // domain's values as their defaults where it has them.
  virtual std::vector<OptionInfo> options() const { return {}; }
  // The files configure() read, which a run directory keeps (DataFile).
  virtual std::vector<DataFile> data_files() const { return {}; }
  // Throws Error if some instance cannot be set up within these capacities (e.g. more inputs
  // than ds holds); the loader calls it once per family.
  virtual void check_limits(const Limits& /*limits*/) const {}
  // Instructions this domain adds to the languages that name them.
  virtual std::vector<DomainInstruction> instructions() const { return {}; }
  // Throws Error if n is not an instance of this domain (a task's, as [[tasks]] instances name it).
  virtual void check_instance(int64_t n) const = 0;
  // The tapes of instance n's task, each named by the instance it is set up for (the n that
  // state_cells, make_world and init get): one program must solve all of them, one ring
  // (docs/search.md, "Rings and variants"). One tape, n itself, by default; an examples problem
  // has one per training example.
  virtual std::vector<int64_t> tapes(int64_t n) const { return {n}; }
  // Whether the instances are separate problems (the examples domain: each its own function) and
  // not sizes of one (1^n2^n's n): a fresh program is then tested on its own task's tapes only,
  // whatever the variant.
  virtual bool separate_instances() const { return false; }
  // How many instances [[tasks]] gets when it names none (instances 1..count), or 0 if it must
  // name them.
  virtual int64_t instance_count() const { return 0; }
  // The task's name after the domain's, e.g. "n=3" or an OEIS sequence's A-number.
  virtual std::string instance_label(int64_t n) const { return "n=" + std::to_string(n); }
  // What instance n is, in words (an OEIS sequence's name), or "".
  virtual std::string instance_description(int64_t /*n*/) const { return {}; }
  // Number of tape cells the domain needs for a tape of instance n (as tapes() names it).
  virtual int64_t state_cells(int64_t /*n*/) const { return 0; }
  // State beyond cells (a physics world) for a new tape of instance n, or nullptr.
  virtual std::unique_ptr<Restorable> make_world(int64_t /*n*/) const { return nullptr; }
  // Whether a run on this domain's tapes may be continued from a copy of the cells it wrote
  // (the search continues long root runs across phases): so unless an instruction reads the
  // budget left (Exec::budget_left) or the domain keeps state beyond cells.
  virtual bool continuable() const { return true; }
  // Adaptive task sequences (the snake's "walk twice as far as before"): the instance of the task
  // after one whose instance was `previous` and whose solution gave `results`; 0 ends the
  // sequence. Non-adaptive domains run the instances first..last of their family in order.
  virtual bool adaptive() const { return false; }
  virtual int64_t next_instance(int64_t /*previous*/, const nlohmann::json& /*results*/) const {
    return 0;
  }
  // Writes the inputs (on ds) and domain cells of a tape of instance n (as tapes() names it) into
  // a freshly reset tape.
  virtual void init(Tape& tp, int64_t n) const = 0;
  // The goal test, run after every executed instruction or at the program's end (goal_timing);
  // its cost is added to *cost.
  virtual bool solved(const Tape& tp, Time* cost) const = 0;
  // When solved() is asked: each domain says which (no default: the choice decides what a
  // solution means).
  virtual GoalTiming goal_timing() const = 0;
  // The tapes held out of instance n's task: examples the search never sees, on which the program
  // that solves the task is run once it is found, to say whether it computes what was asked
  // beyond them (TaskResult::held_out). Named as tapes() names them; none by default.
  virtual std::vector<int64_t> held_out(int64_t /*n*/) const { return {}; }
  // What a report shows of a tape after a run (e.g. the number of Hanoi moves).
  virtual nlohmann::json results(const Tape& /*tp*/) const { return nlohmann::json::object(); }
  // One line a trace prints after each of this domain's instructions (e.g. the robot's position),
  // or "" for none.
  virtual std::string note(const Tape& /*tp*/) const { return {}; }
  // The instance `oops exec` runs when none is given; `first` is the family's first instance.
  virtual int64_t default_instance(int64_t first) const { return first; }
  // What this domain does to save wall time (e.g. a cache's hits and size), as an object of named
  // reports such as {"physics_cache": {...}}, or null. Cumulative since the domain was made; it
  // changes nothing in a search and may differ between runs, so it is reported beside the results,
  // never among them. May be called while other threads search.
  virtual nlohmann::json statistics() const { return nullptr; }

  // The interpreter for this domain's tapes, with the contract of Runner (machine/interpreter.hpp),
  // or nullptrs: run() and ring_runner() then use the loop that calls solved(). Not virtual, so
  // that run() stays cheap to enter.
  const Runners& runners() const { return runners_; }

 protected:
  Domain() = default;
  // A domain whose goal test G (the same test as solved()) should be compiled into the loop
  // passes run_loop<G> (machine/interpreter_loop.hpp).
  explicit Domain(Runners runners) : runners_(runners) {}

 private:
  Runners runners_;
};

// Domains by name, as an experiment names them: the registry (domains/registry.hpp) lists the
// built-in ones.
using DomainList = std::vector<const Domain*>;
// The one of `domains` called `name` (nullptr if none).
const Domain* find_domain(const DomainList& domains, const std::string& name);
// The instructions of all of `domains` (a language may name any of them; one executed on another
// domain's tape halts).
std::vector<DomainInstruction> domain_instructions(const DomainList& domains);

// A zeroed tape for instance n of `domain` (as Domain::tapes names it), sized for model m.
Tape make_task_tape(const Limits& limits, int32_t max_token, const Domain* domain, int64_t n);
// (Re)initialises a task tape: empty state, main frame at ip, pats[0] = pattern, then the
// domain's inputs. Deterministic: equal arguments give bitwise-equal tapes.
void init_task_tape(Tape& tp, Addr ip, const std::vector<Value>& pattern);

}  // namespace oops
