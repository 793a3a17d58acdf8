// 1^n2^n (docs/semantics.md, "1^n2^n"): the input n is on ds; the goal is that the 2n topmost
// entries of Ds are n ones followed by n twos (bottom to top). The test costs as many units as Ds
// cells it reads.
#include "domains/symmetry/symmetry.hpp"

#include "machine/exec.hpp"
#include "machine/interpreter_loop.hpp"

namespace oops {

namespace {

Flow push_to_D(Exec& x, Value v) {
  const Value Dp = x.tape.Dp();
  if (Dp >= x.tape.limits().Ds) return x.halt("Ds overflow");
  if (!x.charge(1)) return Flow::INTERRUPT;
  x.log.set(x.tape.cells()[x.tape.Ds0() + Dp + 1], v);
  x.log.set(x.tape.cells()[Tape::DDP], Dp + 1);
  return Flow::CONTINUE;
}

// solved when the 2n topmost entries of Ds are n ones then n twos; costs the cells read (at least
// 1)
struct SymmetryGoal {
  static constexpr bool present = true;
  static constexpr bool reads_registers = false;  // Ds only
  int64_t n;
  const Cell *Dp_cell, *Ds;  // Dp, and Ds[0] (Ds[k] is Ds[k].v)
  explicit SymmetryGoal(const Tape& tp)
      : n(tp.instance), Dp_cell(tp.cells() + Tape::DDP), Ds(tp.cells() + tp.Ds0()) {}
  GoalTest operator()(const Tape&) const {
    const int64_t Dp = Dp_cell->v;
    // scan from the top: n twos, then n ones; stop at the first mismatch
    int64_t read = 0;
    bool ok = true;
    for (int64_t k = 0; k < 2 * n; ++k) {
      if (Dp - k < 1) {
        ok = false;
        break;
      }
      ++read;
      if (Ds[Dp - k].v != (k < n ? 2 : 1)) {
        ok = false;
        break;
      }
    }
    return {ok, read > 0 ? read : 1};
  }
};

}  // namespace

Symmetry::Symmetry() : Domain(run_loop<SymmetryGoal>) {}

const Symmetry& Symmetry::instance() {
  static const Symmetry s;
  return s;
}

std::vector<DomainInstruction> Symmetry::instructions() const {
  return {
      {"1toD", [](Exec& x) { return push_to_D(x, 1); }, 0, 0, "( -- ) push 1 onto Ds"},
      {"2toD", [](Exec& x) { return push_to_D(x, 2); }, 0, 0, "( -- ) push 2 onto Ds"},
  };
}

void Symmetry::check_instance(int64_t n) const {
  if (n < 1 || n > 100000)
    throw Error("symmetry: instance n = " + std::to_string(n) + " is not in 1..100000");
}

void Symmetry::init(Tape& tp, int64_t n) const {
  tp.init_set(tp.ds0() + 1, n);
  tp.init_set(Tape::DP, 1);
}

bool Symmetry::solved(const Tape& tp, Time* cost) const {
  const GoalTest g = SymmetryGoal(tp)(tp);
  *cost += g.cost;
  return g.solved;
}

nlohmann::json Symmetry::results(const Tape& tp) const { return {{"Ds", tp.Ds_values()}}; }

}  // namespace oops
