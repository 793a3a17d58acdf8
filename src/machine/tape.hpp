// Tape: all mutable state of one task (docs/semantics.md, "Machine model"), and the undo log that
// makes every write reversible, so that Try backtracks exactly (docs/search.md, "Try").
//
// A tape is one flat array of cells carved into fields, like mjData: the header (stack pointers,
// curp, quote flag), ds, Ds, cs (3 cells a frame), fns (3 cells a function), pats (a pattern is
// sum, nonzero count and one numerator per token number) and the domain's cells. Each cell carries
// the epoch of the last Try invocation that saved it, so a cell is logged at most once per
// invocation and undo costs at most as much as the execution it undoes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/types.hpp"

namespace oops {

class Domain;

// State that is not made of tape cells (the snake's physics world). It is undone as one cell:
// snapshot() saves the current state and returns a handle; restore(handle) brings that state
// back. Snapshots are taken and restored in LIFO order, so a stack of saved states suffices.
class Restorable {
 public:
  virtual ~Restorable() = default;
  virtual uint64_t snapshot() = 0;
  virtual void restore(uint64_t handle) = 0;
};

struct Cell {
  Value v;
  uint64_t stamp;  // epoch in which the old value was last saved
};

// Prewired capacities (docs/semantics.md, "Capacities"); exceeding any of them is illegal use.
struct Limits {
  int64_t ds = 1000000;
  int64_t Ds = 1000000;
  int64_t cs = 10000;
  int64_t fns = 10000;
  int64_t pats = 16;
};

class UndoLog {
 public:
  struct Entry {
    Cell* cell;  // nullptr: an external object's snapshot (the newest of external_)
    Value old;
  };
  UndoLog() { grow(); }
  UndoLog(const UndoLog&) = delete;
  UndoLog& operator=(const UndoLog&) = delete;

  // Writes v into c, saving the old value if c was not yet saved in the current epoch.
  // Inline and branch-light: it runs for almost every instruction; growing is out of line.
  [[gnu::always_inline]] void set(Cell& c, Value v) {
    if (c.stamp != epoch_) {
      if (top_ == end_) [[unlikely]]
        grow();
      *top_++ = {&c, c.v};
      c.stamp = epoch_;
    }
    c.v = v;
  }
  // Saves `obj` before its first change in the current epoch; `stamp` is a tape cell that stands
  // for it (its value counts the saves). Call before every change of obj.
  void save_external(Cell& stamp, Restorable& obj) {
    if (stamp.stamp == epoch_) return;
    set(stamp, stamp.v + 1);
    if (top_ == end_) [[unlikely]]
      grow();
    *top_++ = {nullptr, static_cast<Value>(external_.size())};
    external_.push_back({&obj, obj.snapshot()});
  }
  size_t mark() const { return static_cast<size_t>(top_ - entries_.data()); }
  // The entries saved since `mark`, oldest first: [since(mark), top()).
  const Entry* since(size_t mark) const { return entries_.data() + mark; }
  const Entry* top() const { return top_; }
  // Starts a new epoch: the next write to any cell is saved again (one epoch per Try invocation).
  void next_epoch() { ++epoch_; }
  // The current epoch: never repeats, so it also names the Try invocation that started it.
  uint64_t epoch() const { return epoch_; }
  // Restores every cell written since `mark`, newest first.
  void undo_to(size_t mark) {
    Entry* const stop = entries_.data() + mark;
    if (external_.empty()) [[likely]] {
      // no external object saved (only a world has them): every entry is a cell; two a round,
      // newest first (Try undoes a few entries per invocation, so the loop's own count matters)
      Entry* p = top_;
      while (p >= stop + 2) {
        p -= 2;
        p[1].cell->v = p[1].old;
        p[0].cell->v = p[0].old;
      }
      if (p > stop) {
        --p;
        p->cell->v = p->old;
      }
      top_ = p;
      return;
    }
    while (top_ > stop) {
      const Entry& e = *--top_;
      if (e.cell) [[likely]] {
        e.cell->v = e.old;
      } else {
        external_.back().obj->restore(external_.back().handle);
        external_.pop_back();
      }
    }
  }
  size_t size() const { return mark(); }

 private:
  struct External {
    Restorable* obj;
    uint64_t handle;
  };
  void grow();  // doubles the capacity, keeping the entries

  std::vector<Entry> entries_;  // capacity; [data, top_) are the saved entries
  Entry* top_ = nullptr;
  Entry* end_ = nullptr;
  std::vector<External> external_;
  uint64_t epoch_ = 1;
};

class Tape {
 public:
  // header cells
  static constexpr int64_t DP = 0, DDP = 1, CP = 2, FNP = 3, PATP = 4, CURP = 5, QUOTE = 6;
  // BIASED counts the changes of numerators by bias-shifting instructions: while it is 0 and
  // curp is 0, the task's distribution is still its initial one (the search precomputes that)
  static constexpr int64_t BIASED = 7;
  static constexpr int64_t HEADER = 8;
  // ds follows the header: ds[k] is cell DS0 + k on every tape (one base pointer for both)
  static constexpr int64_t DS0 = HEADER;

  // A zeroed tape for a language whose largest token number is max_token, with domain_cells cells
  // for the domain's state. Untouched capacity costs no memory (calloc maps zero pages lazily).
  Tape(const Limits& limits, int32_t max_token, int64_t domain_cells);
  // The number of cells such a tape has; with sizeof(Cell), its memory once every cell is used.
  static int64_t cells_for(const Limits& limits, int32_t max_token, int64_t domain_cells);
  ~Tape();
  Tape(const Tape&) = delete;
  Tape& operator=(const Tape&) = delete;
  Tape(Tape&& o) noexcept;

  Cell* cells() { return cells_; }
  const Cell* cells() const { return cells_; }
  Value get(int64_t i) const { return cells_[i].v; }
  const Limits& limits() const { return limits_; }
  int64_t size() const { return size_; }  // number of cells

  // offsets of element 0 of each field
  int64_t ds0() const { return DS0; }     // ds[k] at ds0 + k, k = 1..ds cap
  int64_t Ds0() const { return Ds0_; }    // Ds[k] at Ds0 + k
  int64_t cs0() const { return cs0_; }    // frame k: ip, base, out at cs0 + 3k, k = 0..cs cap
  int64_t fns0() const { return fns0_; }  // function k: code, in, out at fns0 + 3k, k = 1..fns cap
  int64_t pat0(int64_t k) const { return pats0_ + k * pat_stride_; }  // sum, nonzero, num[1..]
  int64_t dom0() const { return dom0_; }                              // domain cells
  // the same fields as pointers, kept so that the interpreter switches tapes with loads alone
  Cell* ds_cells() const { return cells_ + DS0; }    // ds[k] at ds_cells()[k]
  Cell* cs_cells() const { return cs_cells_; }       // frame k at cs_cells()[3k]
  Cell* dom_cells() const { return dom_cells_at_; }  // domain cell k at dom_cells()[k]
  int64_t domain_cells() const { return dom_cells_; }
  int32_t max_token() const { return max_token_; }

  // convenient reads
  Value dp() const { return get(DP); }
  Value ds(int64_t k) const { return get(DS0 + k); }
  Value Dp() const { return get(DDP); }
  Value Ds(int64_t k) const { return get(Ds0_ + k); }
  Value cp() const { return get(CP); }
  Addr ip() const { return get(cs0_ + 3 * get(CP)); }
  Value base() const { return get(cs0_ + 3 * get(CP) + 1); }
  bool quoting() const { return get(QUOTE) != 0; }
  // probability numerator of token z in the current pattern, and the shared denominator
  Value numerator(Token z) const { return get(pat0(get(CURP)) + 1 + z); }
  Value denominator() const { return get(pat0(get(CURP))); }
  std::vector<Value> ds_values() const;  // ds[1..dp]
  std::vector<Value> Ds_values() const;  // Ds[1..Dp]

  // Un-logged writes, for task initialisation only (outside any search).
  void init_set(int64_t i, Value v) { cells_[i].v = v; }
  // Resets every field to the empty task state: empty stacks, the main frame (cp = 0, base 0,
  // out -1) at `ip`, and `pattern` (numerators indexed by token, [0] unused) as pats[0].
  void reset(Addr ip, const std::vector<Value>& pattern);
  // Byte-exact comparison of the cell values (for tests).
  bool same_values(const Tape& o) const;
  uint64_t hash() const;  // FNV-1a over all cell values

  const Domain* domain = nullptr;  // the task's domain: goal test and domain instructions
  int64_t instance = 0;            // the task's instance size n
  // the domain's state beyond cells (e.g. a physics world), owned by the tape; every change to
  // it is preceded by UndoLog::save_external
  std::unique_ptr<Restorable> world;

 private:
  Limits limits_;
  int32_t max_token_;
  int64_t pat_stride_, Ds0_, cs0_, fns0_, pats0_, dom0_, dom_cells_, size_;
  Cell* cells_ = nullptr;
  Cell *cs_cells_ = nullptr, *dom_cells_at_ = nullptr;
};

}  // namespace oops
