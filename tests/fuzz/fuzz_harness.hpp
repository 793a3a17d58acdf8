// The interpreter fuzz case, shared by the libFuzzer target (interpreter_fuzz.cpp) and the
// regression test that replays its findings (tests/fuzz_regression_test.cpp).
//
// Input bytes:
//   [0]     bit 0: task family of the hanoi experiment (0 = 1^n2^n, 1 = Hanoi); bits 1..3: n - 1
//   [1..2]  budget (little endian, 0..65535 units)
//   [3]     bits 0..1: how many leading segments are frozen as self-discovered programs q^1..;
//           bits 2..7: instructions per slice (0 = no slicing)
//   [4]     bits 0..2: k, the number of extra values pushed onto ds above the task's inputs
//   [5..]   k bytes, each an extra value: interesting_value(b) (large values are reachable by
//           programs, e.g. with powr, but rarely by the fuzzer's mutations)
//   then    tokens: byte b < 0xF0 is token 1 + b % max_token; b >= 0xF0 starts a new segment
// After the frozen segments, the next segment is the program; each further segment is appended
// when the program requests a token (as Try prolongs a prefix). At every request or slice end a
// new mark and epoch begin (a nested Try invocation). At the end every level is undone in turn and
// the tape must equal its snapshot at that level bitwise; then the first level is re-run and must
// reproduce its outcome exactly (determinism). Tape invariants are checked after every level.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "domains/hanoi/hanoi.hpp"
#include "domains/registry.hpp"
#include "machine/domain.hpp"
#include "machine/interpreter.hpp"
#include "machine/model.hpp"

namespace oops::fuzz {

struct Env {
  Experiment x;
  std::unique_ptr<Language> lang;
};

inline const Env& env() {
  static const Env e = [] {
    Env v;
    v.x = load_experiment("hanoi");
    v.x.limits.ds = 32;
    v.x.limits.Ds = 32;
    v.x.limits.cs = 8;
    v.x.limits.fns = 4;
    v.x.limits.pats = 3;
    v.lang = std::make_unique<Language>(v.x.language());
    return v;
  }();
  return e;
}

inline Tape copy_of(const Tape& from) {
  Tape t(from.limits(), from.max_token(), from.domain_cells());
  for (int64_t i = 0; i < from.size(); ++i) t.init_set(i, from.get(i));
  t.domain = from.domain;
  t.instance = from.instance;
  return t;
}

inline Value interesting_value(uint8_t b) {
  constexpr Value VMAX = INT64_MAX, VMIN = INT64_MIN;
  static const Value table[] = {VMAX,
                                VMIN,
                                VMAX - 1,
                                VMIN + 1,
                                VMAX / 2,
                                VMAX / 2 + 1,
                                VMIN / 2,
                                Value{1} << 62,
                                Value{1} << 32,
                                -(Value{1} << 32),
                                INT32_MAX,
                                INT32_MIN,
                                1000000,
                                -1000000,
                                256,
                                255,
                                -256,
                                64,
                                63,
                                62};
  constexpr int n = sizeof table / sizeof table[0];
  return b < n ? table[b] : static_cast<Value>(b) - 128;  // else -128+n .. 127
}

// "" if the tape is consistent, else what is wrong.
inline std::string invariants(const Tape& tp, Addr qp) {
  const Limits& l = tp.limits();
  auto in = [](Value v, Value lo, Value hi) { return v >= lo && v <= hi; };
  if (!in(tp.dp(), 0, l.ds)) return "dp out of range";
  if (!in(tp.Dp(), 0, l.Ds)) return "Dp out of range";
  if (!in(tp.cp(), 0, l.cs)) return "cp out of range";
  if (!in(tp.get(Tape::FNP), 0, l.fns)) return "fnp out of range";
  const Value patp = tp.get(Tape::PATP);
  if (!in(patp, 0, l.pats - 1)) return "patp out of range";
  if (!in(tp.get(Tape::CURP), 0, patp)) return "curp out of range";
  if (!in(tp.get(Tape::QUOTE), 0, 1)) return "quote flag not 0/1";
  for (Value k = 0; k <= tp.cp(); ++k) {
    const Value ip = tp.get(tp.cs0() + 3 * k), base = tp.get(tp.cs0() + 3 * k + 1),
                out = tp.get(tp.cs0() + 3 * k + 2);
    if (!(in(ip, 1, qp + 1) || in(ip, -(l.ds + 1), -1))) return "frame ip out of range";
    if (!in(base, 0, l.ds)) return "frame base out of range";
    if (out < -1) return "frame out < -1";
  }
  for (Value p = 0; p <= patp; ++p) {
    const int64_t at = tp.pat0(p);
    Value sum = 0, nonzero = 0;
    for (Token z = 1; z <= tp.max_token(); ++z) {
      const Value v = tp.get(at + 1 + z);
      if (v < 0) return "negative numerator";
      if (__builtin_add_overflow(sum, v, &sum)) return "numerator sum overflows";
      nonzero += v != 0;
    }
    if (sum != tp.get(at)) return "denominator is not the sum of the numerators";
    if (nonzero != tp.get(at + 1)) return "wrong nonzero count";
    if (nonzero < 2) return "fewer than two tokens with nonzero probability";
  }
  if (tp.domain == &Hanoi::instance()) {
    const int64_t n = tp.instance;
    int64_t disks = 0;
    for (int p = 1; p <= 3; ++p) {
      const Value top = tp.get(tp.dom0() + Hanoi::top(tp, p));
      if (!in(top, 0, n)) return "peg top out of range";
      disks += top;
      for (Value k = 2; k <= top; ++k)
        if (tp.get(tp.dom0() + Hanoi::slot(tp, p, k)) >=
            tp.get(tp.dom0() + Hanoi::slot(tp, p, k - 1)))
          return "a bigger disk on a smaller one";
    }
    if (disks != n) return "disks lost or created";
    if (tp.get(tp.dom0() + Hanoi::moves(tp)) < 0) return "negative move count";
  }
  return "";
}

// The input of a case: byte 0 (family and n), the budget, byte 3 (frozen segments and slice), the
// extra values (bytes for interesting_value) and the segments as program text.
inline std::vector<uint8_t> encode(uint8_t b0, uint16_t budget, uint8_t b3,
                                   const std::vector<std::string>& segments,
                                   const std::vector<uint8_t>& extra = {}) {
  const Language& lang = *env().lang;
  std::vector<uint8_t> v = {b0, static_cast<uint8_t>(budget & 0xff),
                            static_cast<uint8_t>(budget >> 8), b3,
                            static_cast<uint8_t>(extra.size())};
  for (uint8_t b : extra) v.push_back(b);
  for (size_t k = 0; k < segments.size(); ++k) {
    if (k) v.push_back(0xF0);
    for (Token z : lang.parse(segments[k])) v.push_back(static_cast<uint8_t>(z - 1));
  }
  return v;
}

// The published programs (docs/fidelity.md): the fifth 1^n2^n program, the general 1^n2^n solver
// and the Hanoi solver, which uses both.
inline const char* const kP5 =
    "defnp 2toD grt c2 c2 endnp boostq delD delD bsf 2toD fromD delD delD delD fromD bsf by2 "
    "bsf by2 fromD delD delD fromD cpnb bsf";
inline const char* const kSolver = "defnp c1 calltp c2 endnp";
inline const char* const kHanoi = "c3 dec boostq defnp c4 calltp c3 c5 calltp endnp";

// Runs one fuzz case; "" if every check held, else what failed.
inline std::string check_case(const uint8_t* data, size_t size) {
  if (size < 5) return "";
  const Env& E = env();
  const size_t family = data[0] & 1;
  const int64_t n = 1 + ((data[0] >> 1) & 7);
  const Time limit = Time{data[1]} | (Time{data[2]} << 8);
  const size_t n_frozen = data[3] & 3;
  const int64_t slice = data[3] >> 2 ? data[3] >> 2 : INT64_MAX;
  std::vector<Value> extra;
  size_t i = 5;
  for (int k = data[4] & 7; k > 0 && i < size; --k) extra.push_back(interesting_value(data[i++]));
  std::vector<std::vector<Token>> seg(1);
  for (; i < size; ++i) {
    if (data[i] >= 0xF0)
      seg.emplace_back();
    else
      seg.back().push_back(static_cast<Token>(1 + data[i] % E.lang->max_token()));
  }

  Model m(*E.lang, E.x.limits);
  std::vector<std::vector<Token>> found;
  size_t next = 0;
  for (; next < n_frozen && next + 1 < seg.size(); ++next)
    if (!seg[next].empty()) found.push_back(seg[next]);  // an empty segment freezes nothing
  const Program program = m.setup_programs(found, seg[next++]);
  const Addr start = program.start;
  Addr qp = program.end;
  const Addr qp0 = qp;

  Tape tp = make_task_tape(m.limits, m.lang.max_token(), E.x.families[family].domain, n);
  init_task_tape(tp, start, E.x.initial_pattern(m.lang, family));
  for (Value v : extra) {
    tp.init_set(tp.ds0() + tp.dp() + 1, v);
    tp.init_set(Tape::DP, tp.dp() + 1);
  }
  const Tape initial = copy_of(tp);
  if (std::string e = invariants(tp, qp); !e.empty()) return "initial tape: " + e;

  UndoLog log;
  log.next_epoch();
  Time t = 0;
  uint64_t steps = 0;
  struct Level {
    size_t mark;
    Tape snapshot;
  };
  std::vector<Level> levels;
  RunResult first{Stop::STEPS}, r{Stop::STEPS};
  Time first_t = 0;
  uint64_t first_hash = 0;
  for (int level = 0; level < 64; ++level) {
    if (level > 0) {
      if (r.stop == Stop::REQUEST) {
        if (next >= seg.size()) break;
        for (Token z : seg[next++]) m.set_code(++qp, z);
      } else if (r.stop != Stop::STEPS) {
        break;
      }
      log.next_epoch();
      levels.push_back({log.mark(), copy_of(tp)});
    }
    r = run(m, qp, tp, log, t, limit, slice, steps);
    if (t > limit) return "time beyond the limit";
    if (r.stop == Stop::HALT && r.reason == nullptr) return "halt without a reason";
    if (std::string e = invariants(tp, qp); !e.empty())
      return "after level " + std::to_string(level) + ": " + e;
    if (level == 0) {
      first = r;
      first_t = t;
      first_hash = tp.hash();
    }
  }
  for (size_t k = levels.size(); k-- > 0;) {
    log.undo_to(levels[k].mark);
    if (!tp.same_values(levels[k].snapshot))
      return "undo to level " + std::to_string(k + 1) + " differs";
  }
  log.undo_to(0);
  if (!tp.same_values(initial)) return "undo to the start differs";

  // determinism: the first level again, from the restored tape
  log.next_epoch();
  Time t2 = 0;
  RunResult again = run(m, qp0, tp, log, t2, limit, slice, steps);
  if (again.stop != first.stop || t2 != first_t || tp.hash() != first_hash) return "re-run differs";
  log.undo_to(0);
  if (!tp.same_values(initial)) return "second undo differs";
  return "";
}

}  // namespace oops::fuzz
