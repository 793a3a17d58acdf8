#include "machine/model.hpp"

#include <algorithm>

namespace oops {

Model::Model(Language language, Limits lim) : lang(std::move(language)), limits(lim) {
  code.assign(1, 0);
  for (const DeclaredProgram& d : lang.declared())
    for (Token z : d.body) code.push_back(z);
  a_frozen = code_end();
  a_last = a_frozen + 1;  // none found yet: the first search starts fresh (docs/search.md)
  running_start = a_last;
}

FrozenCode Model::frozen() const {
  return {{code.begin() + 1, code.begin() + a_frozen + 1}, a_last, discovered};
}

void Model::restore(const FrozenCode& f) {
  code.assign(1, 0);
  code.insert(code.end(), f.code.begin(), f.code.end());
  a_frozen = f.a_frozen();
  a_last = f.a_last;
  discovered = f.discovered;
}

bool Model::has_frozen(const FrozenCode& f) const {
  return a_frozen == f.a_frozen() && a_last == f.a_last && discovered == f.discovered &&
         std::equal(f.code.begin(), f.code.end(), code.begin() + 1);
}

void Model::grow_code(Addr a) { code.resize(static_cast<size_t>(a) + 1, 0); }

Addr Model::freeze(const std::vector<Token>& tokens) {
  Addr start = a_frozen + 1;
  code.resize(static_cast<size_t>(start));
  for (Token z : tokens) code.push_back(z);
  a_frozen = code_end();
  return start;
}

bool Model::frozen_program(Value k, Addr qp, Program* p) const {
  const auto& d = lang.declared();
  if (k == 0 && lang.semantics().program_zero) {
    *p = {running_start, qp};
    return true;
  }
  if (k >= 1 && k <= static_cast<Value>(d.size())) {
    *p = {d[k - 1].start, d[k - 1].end};
    return true;
  }
  return k > static_cast<Value>(d.size()) &&
         discovered_program(k - static_cast<Value>(d.size()), qp, p);
}

bool Model::discovered_program(Value k, Addr qp, Program* p) const {
  if (k == 0 && lang.semantics().program_zero) {
    *p = {running_start, qp};
    return true;
  }
  if (k < 1 || k > static_cast<Value>(discovered.size())) return false;
  *p = discovered[static_cast<size_t>(k - 1)];
  return true;
}

void Model::record_solution(Addr start) {
  if (discovered.empty() || discovered.back().start != start)
    discovered.push_back({start, a_frozen});
  else
    discovered.back().end = a_frozen;
}

Program Model::setup_programs(const std::vector<std::vector<Token>>& found,
                              const std::vector<Token>& current) {
  for (const std::vector<Token>& p : found) {
    const Addr start = freeze(p);
    a_last = start;
    record_solution(start);
  }
  const Addr start = a_frozen + 1;
  for (size_t k = 0; k < current.size(); ++k) set_code(start + static_cast<Addr>(k), current[k]);
  running_start = start;
  return {start, start + static_cast<Addr>(current.size()) - 1};
}

}  // namespace oops
