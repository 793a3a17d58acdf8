#include "machine/tape.hpp"

#include <algorithm>
#include <cstdlib>
#include <new>

#include "core/hash.hpp"

namespace oops {

void UndoLog::grow() {
  const size_t used = mark();
  entries_.resize(std::max<size_t>(1024, 2 * entries_.size()));
  top_ = entries_.data() + used;
  end_ = entries_.data() + entries_.size();
}

Tape::Tape(const Limits& limits, int32_t max_token, int64_t domain_cells)
    : limits_(limits), max_token_(max_token), dom_cells_(domain_cells) {
  pat_stride_ = int64_t{max_token} + 2;
  Ds0_ = DS0 + limits.ds + 1;
  cs0_ = Ds0_ + limits.Ds + 1;
  fns0_ = cs0_ + 3 * (limits.cs + 1);
  pats0_ = fns0_ + 3 * (limits.fns + 1);
  dom0_ = pats0_ + limits.pats * pat_stride_;
  size_ = dom0_ + domain_cells;
  cells_ = static_cast<Cell*>(std::calloc(static_cast<size_t>(size_), sizeof(Cell)));
  if (!cells_) throw std::bad_alloc();
  cs_cells_ = cells_ + cs0_;
  dom_cells_at_ = cells_ + dom0_;
}

int64_t Tape::cells_for(const Limits& limits, int32_t max_token, int64_t domain_cells) {
  // the constructor's layout, summed (tests/undo_test.cpp checks that they agree)
  return HEADER + (limits.ds + 1) + (limits.Ds + 1) + 3 * (limits.cs + 1) + 3 * (limits.fns + 1) +
         limits.pats * (int64_t{max_token} + 2) + domain_cells;
}

Tape::~Tape() { std::free(cells_); }

Tape::Tape(Tape&& o) noexcept
    : domain(o.domain),
      instance(o.instance),
      world(std::move(o.world)),
      limits_(o.limits_),
      max_token_(o.max_token_),
      pat_stride_(o.pat_stride_),
      Ds0_(o.Ds0_),
      cs0_(o.cs0_),
      fns0_(o.fns0_),
      pats0_(o.pats0_),
      dom0_(o.dom0_),
      dom_cells_(o.dom_cells_),
      size_(o.size_),
      cells_(o.cells_),
      cs_cells_(o.cs_cells_),
      dom_cells_at_(o.dom_cells_at_) {
  o.cells_ = nullptr;
}

std::vector<Value> Tape::ds_values() const {
  std::vector<Value> v;
  for (int64_t k = 1; k <= dp(); ++k) v.push_back(ds(k));
  return v;
}

std::vector<Value> Tape::Ds_values() const {
  std::vector<Value> v;
  for (int64_t k = 1; k <= Dp(); ++k) v.push_back(Ds(k));
  return v;
}

void Tape::reset(Addr ip, const std::vector<Value>& pattern) {
  for (int64_t i = 0; i < HEADER; ++i) init_set(i, 0);
  init_set(cs0_ + 0, ip);
  init_set(cs0_ + 1, 0);
  init_set(cs0_ + 2, -1);
  Value sum = 0, nonzero = 0;
  for (size_t z = 1; z < pattern.size() && z <= static_cast<size_t>(max_token_); ++z) {
    init_set(pat0(0) + 1 + static_cast<int64_t>(z), pattern[z]);
    sum += pattern[z];
    nonzero += pattern[z] != 0;
  }
  init_set(pat0(0), sum);
  init_set(pat0(0) + 1, nonzero);
}

bool Tape::same_values(const Tape& o) const {
  if (size_ != o.size_) return false;
  for (int64_t i = 0; i < size_; ++i)
    if (cells_[i].v != o.cells_[i].v) return false;
  return true;
}

uint64_t Tape::hash() const {
  uint64_t h = kFnvOffset;
  for (int64_t i = 0; i < size_; ++i) {
    uint64_t v = static_cast<uint64_t>(cells_[i].v);
    for (int b = 0; b < 8; ++b) {
      h ^= (v >> (8 * b)) & 0xff;
      h *= kFnvPrime;
    }
  }
  return h;
}

}  // namespace oops
