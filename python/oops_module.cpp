// The C++ half of the Python package `oops` (docs/python.md): the run layer's commands with plain
// arguments, JSON text for records (python/oops/__init__.py turns it into dicts), oops::Error as
// oops.Error. The search runs with the GIL released; a progress callback takes it back for each
// call. Built as _oops by python/CMakeLists.txt.
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <csignal>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "domains/registry.hpp"
#include "machine/domain.hpp"
#include "run/commands.hpp"
#include "run/exec.hpp"
#include "run/run.hpp"
#include "run/summary.hpp"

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

// A domain written in Python: an object with init(tape, n) and solved(tape), and optionally
// check_instance(n), state_cells(n) and results(tape). Every call takes the GIL. An exception in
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
        if (t.size() != 2) throw Error("solved must return a bool or (bool, cost)");
        ok = t[0].cast<bool>();
        c = t[1].cast<Time>();
        if (c < 1 || c > (Time{1} << 40)) throw Error("solved's cost is not in 1..2^40");
      } else {
        ok = r.cast<bool>();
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

  std::string name_;
  PyObject* obj_;
  mutable std::mutex mutex_;
  mutable std::string failure_;
  mutable std::atomic<bool> failed_{false};
};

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
  auto d = std::make_shared<PythonDomain>(name, obj);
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
  ExecOutcome o;
  {
    py::gil_scoped_release release;
    o = execute_programs(x, split_programs(program), family, instance, max_time,
                         trace ? &rows : nullptr);
  }
  raise_python_domain_failure();
  nlohmann::json j = exec_json(x, family, instance, o);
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
  m.def("register_domain", &register_python_domain);
  m.def("domain_names", [] {
    std::vector<std::string> names;
    for (const Domain* d : domains()) names.push_back(d->name());
    return names;
  });
}
