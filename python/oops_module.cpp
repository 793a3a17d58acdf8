// The C++ half of the Python package `oops` (docs/python.md): the run layer's commands with plain
// arguments, JSON text for records (python/oops/__init__.py turns it into dicts), oops::Error as
// oops.Error. The search runs with the GIL released; a progress callback takes it back for each
// call. Built as _oops by python/CMakeLists.txt.
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <csignal>
#include <memory>
#include <optional>
#include <string>

#include "domains/registry.hpp"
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
  if (!progress.is_none()) {
    cb->fn = progress;
    opt.on_event = [cb](const nlohmann::json& e) { return (*cb)(e); };
  }
  py::module_ threading = py::module_::import("threading");
  const bool main_thread = threading.attr("current_thread")().is(threading.attr("main_thread")());
  opt.catch_signals = main_thread;
  {
    py::gil_scoped_release release;
    search();
  }
  opt.on_event = nullptr;
  cb->fn = py::object();  // released with the GIL held
  if (cb->raised) throw std::move(*cb->raised);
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
}
