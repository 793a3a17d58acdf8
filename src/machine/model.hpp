// Model: what stays fixed while a prefix runs (as MuJoCo's mjModel beside mjData): the language,
// the code q with its frozen part, and the program boundaries. A Try writes only the single cell
// q[qp+1].
#pragma once

#include <vector>

#include "lang/language.hpp"
#include "machine/tape.hpp"

namespace oops {

struct Program {
  Addr start = 0, end = 0;  // inclusive; end < start is the empty program
  bool operator==(const Program&) const = default;
};

// What a search has frozen (docs/search.md, "Freezing and the programs q^k"): q[1..a_frozen], the
// start of the most recent program, and the programs found. The one value that a checkpoint
// (SearchState), a split phase's setup (PhaseSetup) and a continued root run (Try) take from a
// Model and give back.
struct FrozenCode {
  std::vector<Token> code;  // q[1..a_frozen]
  Addr a_last = 0;
  std::vector<Program> discovered;
  Addr a_frozen() const { return static_cast<Addr>(code.size()); }
  bool operator==(const FrozenCode&) const = default;
};

struct Model {
  explicit Model(Language language, Limits lim = {});

  Language lang;
  Limits limits;
  std::vector<Token> code;          // q: code[a] for a = 1..code_end(); code[0] unused
  Addr a_frozen = 0;                // top frozen address
  Addr a_last = 0;                  // start of the most recently found program
  std::vector<Program> discovered;  // q^1, q^2, ... (docs/search.md): one per start a_last took
  Addr running_start = 0;           // start of the program under test: index 0 of getq/boostq/oldq

  Addr code_end() const { return static_cast<Addr>(code.size()) - 1; }
  // The frozen code, and what the model becomes from one: f's frozen code with nothing after it.
  FrozenCode frozen() const;
  void restore(const FrozenCode& f);
  // Whether frozen() == f (without a copy).
  bool has_frozen(const FrozenCode& f) const;
  // q[a] for a = code_end()+1 grows the code (Try's write of q[qp+1], once per child: inline,
  // growing out of line).
  [[gnu::always_inline]] void set_code(Addr a, Token z) {
    if (a > code_end()) [[unlikely]]
      grow_code(a);
    code[static_cast<size_t>(a)] = z;
  }
  void grow_code(Addr a);  // code_end() = a
  // Appends `tokens` after a_frozen and freezes them; returns the start address.
  Addr freeze(const std::vector<Token>& tokens);

  // Program k for getq/insq (docs/semantics.md, "Programs by number"): 1..D are the declared
  // programs, D+1.. the self-discovered ones, 0 the program under test (running_start..qp). False
  // if there is none.
  bool frozen_program(Value k, Addr qp, Program* p) const;
  // Program k for boostq/oldq: q^k, k = 1.. self-discovered only, 0 the program under test.
  bool discovered_program(Value k, Addr qp, Program* p) const;
  // Records a solution frozen at a_frozen whose program starts at `start` (a new q^n if start is
  // a new start address, else q^n grows).
  void record_solution(Addr start);
  // The set-up of a program run outside the search (oops exec, bench, tests): freezes each of
  // `found` after a_frozen in turn as the search freezes a fresh solution (a_last at its start, a
  // new q^1, q^2, ...), then writes `current` after them, unfrozen, as the program under test
  // (running_start at its start). Returns where `current` lies: {start, qp}, qp = start - 1 if it
  // is empty.
  Program setup_programs(const std::vector<std::vector<Token>>& found,
                         const std::vector<Token>& current);
};

}  // namespace oops
