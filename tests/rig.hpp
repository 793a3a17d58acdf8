// Test helpers: a small machine (language, model, one tape, undo log) that runs a program text
// and gives direct access to every field of the tape.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "domains/hanoi/hanoi.hpp"
#include "domains/registry.hpp"
#include "domains/symmetry/symmetry.hpp"
#include "lang/language.hpp"
#include "machine/domain.hpp"
#include "machine/interpreter.hpp"
#include "machine/model.hpp"
#include "machine/tape.hpp"

namespace oops::test {

inline Limits small_limits() {
  Limits l;
  l.ds = 256;
  l.Ds = 256;
  l.cs = 64;
  l.fns = 64;
  l.pats = 4;
  return l;
}

// The declared programs of every test language: the three workhorses of the experiments
// (addresses 1..33) and two with fixed arity from the paper's listings (docs/semantics.md,
// "Declared programs").
inline std::vector<std::string> test_declarations() {
  return {
      "decl(-1, -1, defnp, c0 toD pushdp dec toD qot def up rt0 dec intpf cpn qot ret)",
      "decl(-1, -1, calltp, qot topf dof intpf cpn qot ret)",
      "decl(-1, -1, endnp, qot ret qot fromD cpnb fromD up delD fromD ex bsf ret)",
      "decl(2, 1, TESTEXP, by2 by2 dec c3 by2 mul mul up mul ret)",
      "decl(1, 1, FAC, up c1 ex rt0 del up dec FAC mul ret)",
  };
}

// Every instruction of instructions.def, after the five domain instructions (1toD=1, 2toD=2,
// mvdsk=3, xAD=4, xSA=5), followed by the declared programs above.
inline Language full_language() {
  std::vector<std::string> names = {"1toD", "2toD", "mvdsk", "xAD", "xSA"};
  for (const PrimitiveInfo& p : primitives()) names.push_back(p.name);
  return Language(names, {}, test_declarations(), all_domain_instructions());
}

// Copies every cell value of `from` into a new tape of the same shape.
inline Tape clone(const Tape& from) {
  Tape t(from.limits(), from.max_token(), from.domain_cells());
  for (int64_t i = 0; i < from.size(); ++i) t.init_set(i, from.get(i));
  t.domain = from.domain;
  t.instance = from.instance;
  return t;
}

// A model whose code is the language's declared programs, then the programs `frozen` (each frozen
// and recorded as a self-discovered program q^1, q^2, ...), then `program` (not frozen), and a tape
// whose main frame starts at the first token of `program`. domain == nullptr: a bare tape without
// goal test (so t counts instruction costs only).
struct Rig {
  Model m;
  Addr start = 0, qp = 0;
  std::unique_ptr<Tape> tp;
  UndoLog log;
  Time t = 0;
  uint64_t steps = 0;

  Rig(Language lang, const std::string& program, const Domain* domain = nullptr, int64_t n = 0,
      const std::vector<std::string>& frozen = {}, Limits lim = small_limits(),
      const std::vector<Value>* pattern = nullptr)
      : m(std::move(lang), lim) {
    std::vector<std::vector<Token>> found;
    for (const std::string& f : frozen) found.push_back(m.lang.parse(f));
    const Program p = m.setup_programs(found, m.lang.parse(program));
    start = p.start;
    qp = p.end;
    std::vector<Value> pat;
    if (pattern) {
      pat = *pattern;
    } else {
      pat.assign(static_cast<size_t>(m.lang.max_token()) + 1, 0);
      for (Token z = 1; z <= m.lang.max_token(); ++z) pat[z] = m.lang.valid(z) ? 1 : 0;
    }
    if (domain) {
      tp = std::make_unique<Tape>(make_task_tape(lim, m.lang.max_token(), domain, n));
      init_task_tape(*tp, start, pat);
    } else {
      tp = std::make_unique<Tape>(lim, m.lang.max_token(), 0);
      tp->reset(start, pat);
    }
  }

  Token tok(const std::string& name) const {
    Token z = m.lang.token(name);
    EXPECT_NE(z, 0) << name;
    return z;
  }

  // --- raw (un-logged) set-up of the tape
  void set_ds(const std::vector<Value>& v) {
    for (size_t k = 0; k < v.size(); ++k)
      tp->init_set(tp->ds0() + 1 + static_cast<int64_t>(k), v[k]);
    tp->init_set(Tape::DP, static_cast<Value>(v.size()));
  }
  void fill_ds(int64_t n, Value v = 7) {
    for (int64_t k = 1; k <= n; ++k) tp->init_set(tp->ds0() + k, v);
    tp->init_set(Tape::DP, n);
  }
  void set_Ds(const std::vector<Value>& v) {
    for (size_t k = 0; k < v.size(); ++k)
      tp->init_set(tp->Ds0() + 1 + static_cast<int64_t>(k), v[k]);
    tp->init_set(Tape::DDP, static_cast<Value>(v.size()));
  }
  void fill_Ds(int64_t n, Value v = 1) {
    for (int64_t k = 1; k <= n; ++k) tp->init_set(tp->Ds0() + k, v);
    tp->init_set(Tape::DDP, n);
  }
  // Makes the program run in a call frame: frame 0 resumes at `ret_ip`, frame 1 runs the program
  // with the given base and out.
  void in_frame(Value base, Value out, Addr ret_ip = 1) {
    const int64_t f0 = tp->cs0();
    const Value ip = tp->get(f0);
    tp->init_set(f0, ret_ip);
    tp->init_set(f0 + 3, ip);
    tp->init_set(f0 + 4, base);
    tp->init_set(f0 + 5, out);
    tp->init_set(Tape::CP, 1);
  }
  // Fills the call stack up to its capacity (less `room` frames) with frames like the current one.
  void full_cs(int64_t room = 0) {
    const int64_t f = tp->cs0() + 3 * tp->cp();
    const Value ip = tp->get(f), base = tp->get(f + 1), out = tp->get(f + 2);
    const int64_t cap = tp->limits().cs - room;
    for (int64_t k = tp->cp() + 1; k <= cap; ++k) {
      tp->init_set(tp->cs0() + 3 * k, ip);
      tp->init_set(tp->cs0() + 3 * k + 1, base);
      tp->init_set(tp->cs0() + 3 * k + 2, out);
    }
    tp->init_set(Tape::CP, cap);
  }
  void add_fn(Addr code, Value in, Value out) {
    const Value f = tp->get(Tape::FNP) + 1;
    tp->init_set(tp->fns0() + 3 * f, code);
    tp->init_set(tp->fns0() + 3 * f + 1, in);
    tp->init_set(tp->fns0() + 3 * f + 2, out);
    tp->init_set(Tape::FNP, f);
  }
  void set_quote(bool q) { tp->init_set(Tape::QUOTE, q ? 1 : 0); }
  // Sets numerator z of pattern k, keeping sum and nonzero count consistent.
  void set_num(int64_t k, Token z, Value v) {
    const int64_t p = tp->pat0(k);
    const Value old = tp->get(p + 1 + z);
    tp->init_set(p + 1 + z, v);
    tp->init_set(p, tp->get(p) - old + v);
    tp->init_set(p + 1, tp->get(p + 1) - (old != 0) + (v != 0));
  }
  void copy_pattern(int64_t from, int64_t to) {
    for (int64_t k = 0; k < int64_t{tp->max_token()} + 2; ++k)
      tp->init_set(tp->pat0(to) + k, tp->get(tp->pat0(from) + k));
  }

  // --- reads
  std::vector<Value> ds() const { return tp->ds_values(); }
  std::vector<Value> Ds() const { return tp->Ds_values(); }
  Value cp() const { return tp->cp(); }
  Value fnp() const { return tp->get(Tape::FNP); }
  Value patp() const { return tp->get(Tape::PATP); }
  Value curp() const { return tp->get(Tape::CURP); }
  bool quote() const { return tp->quoting(); }
  Addr ip() const { return tp->ip(); }
  Value frame(int64_t k, int field) const { return tp->get(tp->cs0() + 3 * k + field); }
  Value fn(int64_t k, int field) const { return tp->get(tp->fns0() + 3 * k + field); }
  Value num(int64_t pat, Token z) const { return tp->get(tp->pat0(pat) + 1 + z); }
  Value sum(int64_t pat) const { return tp->get(tp->pat0(pat)); }
  Value nonzero(int64_t pat) const { return tp->get(tp->pat0(pat) + 1); }
  Value dom(int64_t k) const { return tp->get(tp->dom0() + k); }

  RunResult run(Time limit, int64_t max_steps = INT64_MAX) {
    return oops::run(m, qp, *tp, log, t, limit, max_steps, steps);
  }
};

// The language of experiments/<name>.toml.
inline Experiment experiment(const std::string& name) { return load_experiment(name); }

}  // namespace oops::test
