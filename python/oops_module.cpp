// The C++ half of the Python package `oops` (docs/python.md): the run layer's commands with plain
// arguments, JSON text for records (python/oops/__init__.py turns it into dicts), oops::Error as
// oops.Error. The search runs with the GIL released; a progress callback takes it back for each
// call. Built as _oops by python/CMakeLists.txt.
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <atomic>
#include <csignal>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "domains/registry.hpp"
#include "machine/domain.hpp"
#include "machine/exec.hpp"
#include "run/analysis/exec.hpp"
#include "run/commands/commands.hpp"
#include "run/rundir/run.hpp"
#include "run/rundir/summary.hpp"

namespace py = pybind11;

namespace oops {
namespace {

// The trace of `oops exec --trace` as rows: where, which token, the data stack top first (at most
// 16 entries, as the table prints them) and its depth.
class RowTrace : public TraceSink {
 public:
  void step(const Model& m, const Tape& tp, Addr ip, Token z) override {
    nlohmann::json ds = nlohmann::json::array();
    for (int64_t k = tp.dp(); k >= 1 && k > tp.dp() - 16; --k) ds.push_back(tp.ds(k));
    rows.push_back({{"ip", ip},
                    {"opcode", z},
                    {"name", m.lang.name(z)},
                    {"quoted", tp.quoting() && z != m.lang.token_of(Op::QOT)},
                    {"dp", tp.dp()},
                    {"ds", ds}});
  }
  void finish(const Model&, const Tape&) override {}
  nlohmann::json rows = nlohmann::json::array();
};

// A task tape as a domain written in Python sees it (docs/python.md): reads of ds, Ds and the
// domain's cells; in init() also pushes and cell writes (task initialisation, not logged). Valid
// only during the call it is passed to: afterwards every use is an error, not a read of a tape
// that may be gone.
class TapeView {
 public:
  TapeView(Tape* tp, bool writable) : tp_(tp), writable_(writable) {}
  void invalidate() { tp_ = nullptr; }

  int64_t n() const { return tape().instance; }
  int64_t dp() const { return tape().dp(); }
  int64_t Dp() const { return tape().Dp(); }
  Value ds(int64_t k) const {
    if (k < 1 || k > dp()) throw Error("tape.ds(" + std::to_string(k) + "): not in 1..dp");
    return tape().ds(k);
  }
  Value Ds(int64_t k) const {
    if (k < 1 || k > Dp()) throw Error("tape.Ds(" + std::to_string(k) + "): not in 1..Dp");
    return tape().Ds(k);
  }
  std::vector<Value> ds_values() const { return tape().ds_values(); }
  std::vector<Value> Ds_values() const { return tape().Ds_values(); }
  int64_t cells() const { return tape().domain_cells(); }
  Value cell(int64_t i) const {
    check_cell(i);
    return tape().get(tape().dom0() + i);
  }
  void push(Value v) {
    Tape& t = writable_tape("push");
    if (t.dp() >= t.limits().ds) throw Error("tape.push: ds is full");
    t.init_set(t.ds0() + t.dp() + 1, v);
    t.init_set(Tape::DP, t.dp() + 1);
  }
  void push_D(Value v) {
    Tape& t = writable_tape("push_D");
    if (t.Dp() >= t.limits().Ds) throw Error("tape.push_D: Ds is full");
    t.init_set(t.Ds0() + t.Dp() + 1, v);
    t.init_set(Tape::DDP, t.Dp() + 1);
  }
  void set_cell(int64_t i, Value v) {
    Tape& t = writable_tape("set_cell");
    check_cell(i);
    t.init_set(t.dom0() + i, v);
  }

 private:
  const Tape& tape() const {
    if (!tp_) throw Error("a tape view is used after the call it was passed to");
    return *tp_;
  }
  Tape& writable_tape(const char* what) {
    if (!writable_) throw Error(std::string("tape.") + what + ": only init() writes the tape");
    tape();
    return *tp_;
  }
  void check_cell(int64_t i) const {
    if (i < 0 || i >= cells())
      throw Error("tape cell " + std::to_string(i) + ": not in 0.." + std::to_string(cells() - 1) +
                  " (state_cells(n) says how many)");
  }
  Tape* tp_;
  bool writable_;
};

// What an instruction of a Python domain gets (docs/python.md): the tape's data stack and the
// domain's cells, read freely; charge(c) before any write (the contract of every domain
// instruction, docs/domains.md); writes go through the undo log, so the search can take them back.
// Valid only during its call.
class ExecView {
 public:
  explicit ExecView(Exec* x) : x_(x) {}
  void invalidate() { x_ = nullptr; }

  int64_t n() const { return exec().tape.instance; }
  int64_t dp() const { return exec().dp(); }
  Value ds(int64_t k) const {
    if (k < 1 || k > dp()) throw Error("x.ds(" + std::to_string(k) + "): not in 1..dp");
    return exec().ds(k);
  }
  int64_t cells() const { return exec().tape.domain_cells(); }
  Value cell(int64_t i) const {
    check_cell(i);
    return exec().dom(i);
  }
  Time budget_left() const { return exec().budget_left(); }
  bool charge(Time c) {
    if (c < 0) throw Error("x.charge: a negative cost");
    if (interrupted_) throw Error("x.charge after a charge that failed");
    if (!exec().charge(c)) interrupted_ = true;
    charged_ = charged_ || !interrupted_;
    return !interrupted_;
  }
  void set_ds(int64_t k, Value v) {
    writable();
    if (k < 1 || k > exec().tape.limits().ds)
      throw Error("x.set_ds: no cell ds[" + std::to_string(k) + "]");
    exec().set_ds(k, v);
  }
  void set_dp(int64_t d) {
    writable();
    if (d < 0 || d > exec().tape.limits().ds) throw Error("x.set_dp: not in 0..the ds limit");
    exec().set_dp(d);
  }
  void set_cell(int64_t i, Value v) {
    writable();
    check_cell(i);
    exec().set_dom(i, v);
  }
  // Marks the instruction illegal here (the prefix halts); returns None, for `return x.halt(...)`.
  void halt(const std::string& why) {
    if (charged_) throw Error("x.halt after x.charge: legality is checked first");
    halt_reason_ = why;
    halted_ = true;
  }
  bool halted() const { return halted_; }
  bool interrupted() const { return interrupted_; }
  const std::string& halt_reason() const { return halt_reason_; }

 private:
  Exec& exec() const {
    if (!x_) throw Error("an instruction's view is used after its call");
    return *x_;
  }
  void writable() {
    if (halted_) throw Error("a write after x.halt");
    if (!charged_) throw Error("a write before x.charge (or after one that failed)");
  }
  void check_cell(int64_t i) const {
    if (i < 0 || i >= cells())
      throw Error("cell " + std::to_string(i) + ": not in 0.." + std::to_string(cells() - 1));
  }
  Exec* x_;
  bool charged_ = false, interrupted_ = false, halted_ = false;
  std::string halt_reason_;
};

class PythonDomain;

// The instructions of Python domains: DomainHandler is a plain function pointer, so each
// instruction takes one of these slots, whose trampoline calls its Python function.
constexpr int kPythonInstructionSlots = 64;
struct PythonInstruction {
  const PythonDomain* domain = nullptr;
  PyObject* fn = nullptr;  // never released, as the domain's object
};
PythonInstruction g_slots[kPythonInstructionSlots];
int g_slots_used = 0;

Flow run_python_instruction(int slot, Exec& x);

template <int K>
Flow trampoline(Exec& x) {
  return run_python_instruction(K, x);
}
template <int... K>
constexpr std::array<DomainHandler, sizeof...(K)> make_trampolines(
    std::integer_sequence<int, K...>) {
  return {&trampoline<K>...};
}
constexpr auto kTrampolines =
    make_trampolines(std::make_integer_sequence<int, kPythonInstructionSlots>());

// A domain written in Python: an object with init(tape, n) and solved(tape), and optionally
// check_instance(n), state_cells(n), results(tape), tapes(n), held_out(n), goal_at and
// separate_instances. Every call takes the GIL. An exception in
// init, solved or results cannot unwind through the search: it is recorded (the goal test says
// "not solved" from then on), the run is stopped at its next event, and the exception is raised
// when the run returns.
class PythonDomain final : public Domain {
 public:
  PythonDomain(std::string name, py::object obj)
      : name_(std::move(name)), obj_(obj.release().ptr()) {
    // obj_ is never released: the domain lives for the process, past the interpreter's end
  }
  std::string name() const override { return name_; }
  std::vector<DomainInstruction> instructions() const override { return instructions_; }
  GoalTiming goal_timing() const override { return goal_timing_; }
  // Takes the object's `goal_at`: "every_instruction" (a state goal, the default) or "end" (a
  // function's answer, tested where the program ends).
  void take_goal_timing() {
    py::handle obj(obj_);
    if (!py::hasattr(obj, "goal_at")) return;
    const py::object v = obj.attr("goal_at");
    const std::string s = py::isinstance<py::str>(v) ? v.cast<std::string>() : std::string();
    if (s != "end" && s != "every_instruction")
      throw Error("domain " + name_ + ": goal_at must be \"every_instruction\" or \"end\"");
    goal_timing_ = s == "end" ? GoalTiming::AT_END : GoalTiming::AFTER_EVERY_INSTRUCTION;
  }
  // Takes the object's `separate_instances` (default False): whether its instances are separate
  // problems rather than sizes of one (Domain::separate_instances).
  void take_separate_instances() {
    py::handle obj(obj_);
    if (!py::hasattr(obj, "separate_instances")) return;
    const py::object v = obj.attr("separate_instances");
    if (!py::isinstance<py::bool_>(v))
      throw Error("domain " + name_ + ": separate_instances must be True or False");
    separate_ = v.cast<bool>();
  }
  bool separate_instances() const override { return separate_; }
  // tapes(n) and held_out(n), if the object has them: lists of ints (Domain::tapes, held_out)
  std::vector<int64_t> tapes(int64_t n) const override {
    std::vector<int64_t> t = int_list("tapes", n, {n});
    if (t.empty()) throw Error(name_ + ": tapes(" + std::to_string(n) + ") is empty");
    return t;
  }
  std::vector<int64_t> held_out(int64_t n) const override { return int_list("held_out", n, {}); }
  // Takes the object's `instructions`: (name, function, pops, pushes, help) each, a slot each.
  void take_instructions() {
    py::handle obj(obj_);
    if (!py::hasattr(obj, "instructions")) return;
    for (py::handle item : obj.attr("instructions")) {
      const py::tuple t = py::reinterpret_borrow<py::object>(item).cast<py::tuple>();
      if (t.size() != 5)
        throw Error("domain " + name_ + ": an instruction is (name, function, pops, pushes, help)");
      if (g_slots_used == kPythonInstructionSlots)
        throw Error("domain " + name_ + ": more than " + std::to_string(kPythonInstructionSlots) +
                    " instructions of Python domains");
      py::object fn = t[1];
      if (!PyCallable_Check(fn.ptr()))
        throw Error("domain " + name_ + ": instruction " + py::str(t[0]).cast<std::string>() +
                    ": its function is not callable");
      const int slot = g_slots_used++;
      g_slots[slot] = {this, fn.release().ptr()};
      instructions_.push_back({t[0].cast<std::string>(), kTrampolines[static_cast<size_t>(slot)],
                               t[2].cast<int>(), t[3].cast<int>(), t[4].cast<std::string>()});
    }
  }
  // A Python instruction's run on the tape of `x` (the trampolines' body).
  Flow run_instruction(PyObject* fn, Exec& x) const {
    if (failed_.load(std::memory_order_relaxed)) return x.halt("the Python domain failed");
    py::gil_scoped_acquire gil;
    py::object handle = py::cast(ExecView(&x));
    ExecView* view = handle.cast<ExecView*>();
    Flow flow = Flow::CONTINUE;
    try {
      const py::handle function(fn);  // (not "py::handle(fn)(handle)": a declaration of fn)
      function(handle);
      if (view->halted())
        flow = x.halt(reason(view->halt_reason()));
      else if (view->interrupted())
        flow = Flow::INTERRUPT;
    } catch (py::error_already_set& e) {
      fail(std::string("instruction: ") + e.what());
      flow = x.halt("the Python domain failed");
    } catch (const py::cast_error& e) {
      fail(std::string("instruction: ") + e.what());
      flow = x.halt("the Python domain failed");
    }
    view->invalidate();
    return flow;
  }

  void check_instance(int64_t n) const override {
    py::gil_scoped_acquire gil;
    py::handle obj(obj_);
    if (!py::hasattr(obj, "check_instance")) {
      if (n < 1) throw Error(name_ + ": instance n = " + std::to_string(n) + " is not >= 1");
      return;
    }
    try {
      obj.attr("check_instance")(n);
    } catch (py::error_already_set& e) {
      throw Error(name_ + ": instance n = " + std::to_string(n) + ": " + e.what());
    }
  }
  std::vector<int64_t> int_list(const char* method, int64_t n, std::vector<int64_t> absent) const {
    py::gil_scoped_acquire gil;
    py::handle obj(obj_);
    if (!py::hasattr(obj, method)) return absent;
    const std::string call = name_ + ": " + method + "(" + std::to_string(n) + ")";
    try {
      std::vector<int64_t> out;
      for (py::handle v : obj.attr(method)(n)) {
        if (!py::isinstance<py::int_>(v) || py::isinstance<py::bool_>(v))
          throw Error(call + " must return a list of ints");
        out.push_back(v.cast<int64_t>());
      }
      return out;
    } catch (py::error_already_set& e) {
      throw Error(call + ": " + e.what());
    } catch (const py::cast_error&) {
      throw Error(call + " must return a list of ints");
    }
  }
  int64_t state_cells(int64_t n) const override {
    py::gil_scoped_acquire gil;
    py::handle obj(obj_);
    if (!py::hasattr(obj, "state_cells")) return 0;
    try {
      const int64_t k = obj.attr("state_cells")(n).cast<int64_t>();
      if (k < 0 || k > (int64_t{1} << 24))
        throw Error(name_ + ": state_cells(" + std::to_string(n) + ") = " + std::to_string(k) +
                    " is not in 0..2^24");
      return k;
    } catch (py::error_already_set& e) {
      throw Error(name_ + ": state_cells: " + e.what());
    } catch (const py::cast_error&) {
      throw Error(name_ + ": state_cells must return an int");
    }
  }
  void init(Tape& tp, int64_t n) const override {
    call("init", tp, true, [&](py::handle view) { py::handle(obj_).attr("init")(view, n); });
  }
  bool solved(const Tape& tp, Time* cost) const override {
    if (failed_.load(std::memory_order_relaxed)) {
      *cost += 1;
      return false;
    }
    bool ok = false;
    Time c = 1;
    call("solved", const_cast<Tape&>(tp), false, [&](py::handle view) {
      py::object r = py::handle(obj_).attr("solved")(view);
      if (py::isinstance<py::tuple>(r)) {
        const py::tuple t = r;
        if (t.size() != 2 || !py::isinstance<py::bool_>(t[0]) || !py::isinstance<py::int_>(t[1]))
          throw Error("solved must return True or False, or (bool, cost) with an int cost");
        ok = t[0].cast<bool>();
        c = t[1].cast<Time>();
        if (c < 1 || c > (Time{1} << 40)) throw Error("solved's cost is not in 1..2^40");
      } else if (py::isinstance<py::bool_>(r)) {
        ok = r.cast<bool>();
      } else {
        // None (a forgotten return) taken as False would search on without end
        throw Error("solved must return True or False, or (bool, cost), not " +
                    std::string(py::str(py::type::handle_of(r).attr("__name__"))));
      }
    });
    *cost += c;
    return ok && !failed_.load(std::memory_order_relaxed);
  }
  nlohmann::json results(const Tape& tp) const override {
    nlohmann::json j = nlohmann::json::object();
    if (failed_.load(std::memory_order_relaxed)) return j;
    call("results", const_cast<Tape&>(tp), false, [&](py::handle view) {
      py::handle obj(obj_);
      if (!py::hasattr(obj, "results")) return;
      py::object r = obj.attr("results")(view);
      const std::string text = py::module_::import("json").attr("dumps")(r).cast<std::string>();
      j = nlohmann::json::parse(text);
      if (!j.is_object()) throw Error("results must return a dict");
    });
    return j;
  }

  // The first exception a call raised ("" if none), and forgetting it (before a new run).
  std::string failure() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return failure_;
  }
  bool failed() const { return failed_.load(); }
  void clear_failure() {
    std::lock_guard<std::mutex> lock(mutex_);
    failure_.clear();
    failed_ = false;
  }

 private:
  template <class F>
  void call(const char* what, Tape& tp, bool writable, F&& f) const {
    py::gil_scoped_acquire gil;
    // the view is Python's (the domain may keep it); once the call returns it reads no tape
    py::object handle = py::cast(TapeView(&tp, writable));
    TapeView* view = handle.cast<TapeView*>();
    try {
      f(handle);
    } catch (py::error_already_set& e) {
      fail(std::string(what) + ": " + e.what());
    } catch (const py::cast_error& e) {
      fail(std::string(what) + ": " + e.what());
    } catch (const Error& e) {
      fail(std::string(what) + ": " + e.what());
    } catch (const nlohmann::json::exception& e) {
      fail(std::string(what) + ": " + e.what());
    }
    view->invalidate();
  }
  void fail(const std::string& why) const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (failure_.empty()) failure_ = "domain " + name_ + ": " + why;
    failed_ = true;
  }

  // Exec::halt keeps a pointer to its reason: the reasons are kept here (at most 1000 distinct)
  const char* reason(const std::string& why) const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (reasons_.size() >= 1000 && !reasons_.count(why)) return "halted by the Python domain";
    return reasons_.insert(why).first->c_str();
  }

  std::string name_;
  PyObject* obj_;
  std::vector<DomainInstruction> instructions_;
  GoalTiming goal_timing_ = GoalTiming::AFTER_EVERY_INSTRUCTION;
  bool separate_ = false;
  mutable std::set<std::string> reasons_;
  mutable std::mutex mutex_;
  mutable std::string failure_;
  mutable std::atomic<bool> failed_{false};
};

Flow run_python_instruction(int slot, Exec& x) {
  const PythonInstruction& p = g_slots[slot];
  return p.domain->run_instruction(p.fn, x);
}

// The Python domains registered so far (register_domain keeps them for the process).
std::vector<PythonDomain*>& python_domains() {
  static std::vector<PythonDomain*> all;
  return all;
}

bool a_python_domain_failed() {
  for (const PythonDomain* d : python_domains())
    if (d->failed()) return true;
  return false;
}

// Raises the first failure of a Python domain as oops.Error, and forgets them all.
void raise_python_domain_failure() {
  std::string why;
  for (PythonDomain* d : python_domains()) {
    if (why.empty()) why = d->failure();
    d->clear_failure();
  }
  if (!why.empty()) throw Error(why);
}

void register_python_domain(const std::string& name, py::object obj) {
  for (const char* required : {"init", "solved"})
    if (!py::hasattr(obj, required))
      throw Error("domain " + name + ": the object has no " + required + "() method");
  if (find_domain(name)) throw Error("a domain called '" + name + "' is registered already");
  auto d = std::make_shared<PythonDomain>(name, obj);
  d->take_instructions();
  d->take_goal_timing();
  d->take_separate_instances();
  register_domain(d);
  python_domains().push_back(d.get());
}

// A progress callback from Python, called with the GIL held; an exception it raises stops the run
// (the checkpoint is kept) and is raised again once the run has ended.
struct Callback {
  py::object fn;
  std::optional<py::error_already_set> raised;

  bool operator()(const nlohmann::json& event) {
    if (raised) return false;
    py::gil_scoped_acquire gil;
    try {
      fn(event.dump());
      return true;
    } catch (py::error_already_set& e) {
      raised = std::move(e);
      return false;
    }
  }
};

RunOptions options(const py::object& out, const py::object& tasks, int threads) {
  RunOptions opt;
  if (!out.is_none()) opt.out_dir = py::str(out);
  if (!tasks.is_none()) {
    const long long n = tasks.cast<long long>();
    if (n < 1) throw Error("tasks must be at least 1 (or None: the whole sequence)");
    opt.max_tasks = static_cast<size_t>(n);
  }
  if (threads < 1) throw Error("threads must be at least 1");
  opt.threads = threads;
  opt.quiet = true;
  opt.notices = false;
  return opt;
}

// Runs `search` (run_experiment or resume_experiment with `opt`) with the GIL released and, in
// the main thread (Python's rule for signal handlers), SIGINT and SIGTERM caught by the run loop:
// Ctrl-C stops the search, keeps the checkpoint and raises KeyboardInterrupt. An exception of the
// progress callback stops it too and is raised again.
template <class F>
void search_released(RunOptions& opt, const py::object& progress, F&& search) {
  auto cb = std::make_shared<Callback>();  // shared: RunOptions keeps a copy of on_event
  cb->fn = progress;
  opt.on_event = [cb](const nlohmann::json& e) {
    if (a_python_domain_failed()) return false;  // stop: the failure is raised below
    return cb->fn.is_none() || (*cb)(e);
  };
  py::module_ threading = py::module_::import("threading");
  const bool main_thread = threading.attr("current_thread")().is(threading.attr("main_thread")());
  opt.catch_signals = main_thread;
  for (PythonDomain* d : python_domains()) d->clear_failure();
  {
    py::gil_scoped_release release;
    search();
  }
  opt.on_event = nullptr;
  cb->fn = py::object();  // released with the GIL held
  if (cb->raised) throw std::move(*cb->raised);
  raise_python_domain_failure();
  if (main_thread && stop_signal() == SIGINT) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
}

std::string run_from_python(const Experiment& x, const py::object& out, const py::object& tasks,
                            int threads, const py::object& progress) {
  RunOptions opt = options(out, tasks, threads);
  std::string dir;
  search_released(opt, progress, [&] { dir = run_experiment(x, opt); });
  return dir;
}

void resume_from_python(const std::string& dir, const py::object& tasks, int threads,
                        const py::object& progress) {
  RunOptions opt = options(py::none(), tasks, threads);
  search_released(opt, progress, [&] { resume_experiment(dir, opt); });
}

std::string exec_from_python(const Experiment& x, const std::string& program,
                             std::optional<int64_t> given, const std::string& domain, bool trace,
                             Time max_time) {
  const size_t family = x.family_of(domain);
  // none given: the domain's choice, as oops exec without --instance
  const int64_t instance =
      given ? *given : x.families[family].domain->default_instance(x.families[family].first);
  x.families[family].domain->check_instance(instance);
  if (max_time < 1) throw Error("max_time must be at least 1");
  RowTrace rows;
  TaskRun r;
  {
    py::gil_scoped_release release;
    r = execute_task(x, split_programs(program), family, instance, max_time,
                     trace ? &rows : nullptr);
  }
  raise_python_domain_failure();
  nlohmann::json j = exec_json(x, family, instance, r);
  if (trace) j["trace"] = rows.rows;
  return j.dump();
}

py::list instruction_list(const Experiment& x, const std::string& domain) {
  py::list out;
  for (const InstructionRow& r : instruction_rows(x, x.family_of(domain))) {
    py::dict d;
    d["opcode"] = r.opcode;
    d["name"] = r.name;
    d["group"] = r.group;
    d["pops"] = r.pops;
    d["pushes"] = r.pushes;
    d["probability"] = r.probability;
    d["cost"] = r.cost;
    out.append(d);
  }
  return out;
}

}  // namespace
}  // namespace oops

PYBIND11_MODULE(_oops, m) {
  using namespace oops;
  m.doc() = "The C++ core of the oops package; use the functions of `oops` instead.";

  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      error(e.what());
    } catch (const std::bad_alloc&) {
      PyErr_SetString(PyExc_MemoryError, "oops: out of memory");
    }
  });

  py::class_<Experiment, std::shared_ptr<Experiment>>(m, "Experiment")
      .def_readonly("name", &Experiment::name)
      .def_readonly("description", &Experiment::description)
      .def_readonly("path", &Experiment::path)
      .def_readonly("text", &Experiment::text)
      .def("task_count", [](const Experiment& x) { return x.tasks().size(); })
      .def("domains", [](const Experiment& x) {
        std::vector<std::string> names;
        for (const TaskFamily& f : x.families) names.push_back(f.domain->name());
        return names;
      });
  m.def("load_experiment", [](const std::string& name_or_path) {
    return std::make_shared<Experiment>(load_experiment(name_or_path));
  });
  m.def("parse_experiment", [](const std::string& text, const std::string& source) {
    return std::make_shared<Experiment>(parse_experiment(text, source));
  });
  m.def("run", &run_from_python);
  m.def("resume", &resume_from_python);
  m.def("read_summary", [](const std::string& dir) { return read_summary(dir).dump(); });
  m.def("exec", &exec_from_python);
  m.def("instructions", &instruction_list);

  py::class_<TapeView>(m, "Tape")
      .def_property_readonly("n", &TapeView::n)
      .def_property_readonly("dp", &TapeView::dp)
      .def_property_readonly("Dp", &TapeView::Dp)
      .def("ds", &TapeView::ds)
      .def("Ds", &TapeView::Ds)
      .def("ds_values", &TapeView::ds_values)
      .def("Ds_values", &TapeView::Ds_values)
      .def_property_readonly("cells", &TapeView::cells)
      .def("cell", &TapeView::cell)
      .def("push", &TapeView::push)
      .def("push_D", &TapeView::push_D)
      .def("set_cell", &TapeView::set_cell);
  py::class_<ExecView>(m, "Exec")
      .def_property_readonly("n", &ExecView::n)
      .def_property_readonly("dp", &ExecView::dp)
      .def("ds", &ExecView::ds)
      .def_property_readonly("cells", &ExecView::cells)
      .def("cell", &ExecView::cell)
      .def("budget_left", &ExecView::budget_left)
      .def("charge", &ExecView::charge)
      .def("set_ds", &ExecView::set_ds)
      .def("set_dp", &ExecView::set_dp)
      .def("set_cell", &ExecView::set_cell)
      .def("halt", &ExecView::halt);
  m.def("register_domain", &register_python_domain);
  m.def("domain_options", [](const std::string& name) {
    const Domain* d = find_domain(name);
    if (!d) throw Error("no domain called '" + name + "'");
    std::vector<py::dict> out;
    for (const OptionInfo& o : d->options()) {
      py::dict row;
      row["name"] = o.name;
      row["kind"] = o.kind;
      row["default"] = o.default_value;
      row["doc"] = o.doc;
      out.push_back(row);
    }
    return out;
  });
  m.def("domain_names", [] {
    std::vector<std::string> names;
    for (const Domain* d : domains()) names.push_back(d->name());
    return names;
  });
}
