#include "run/run.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "core/files.hpp"
#include "domains/registry.hpp"
#include "run/atomic_file.hpp"
#include "run/checkpoint.hpp"
#include "run/job_log.hpp"
#include "run/memory_budget.hpp"
#include "run/scorecard.hpp"
#include "run/summary.hpp"
#include "run/text.hpp"
#include "search/mpi.hpp"

namespace oops {

namespace fs = std::filesystem;

namespace {

class Recorder : public SearchObserver {
 public:
  Recorder(const std::string& dir, const RunOptions& opt, size_t n_tasks)
      : events_(dir + "/events.jsonl", std::ios::app), opt_(opt), n_tasks_(n_tasks) {
    if (!events_) throw Error(dir + "/events.jsonl: cannot write");
    start_ = std::chrono::steady_clock::now();
  }
  void event(nlohmann::json j) {
    events_ << j.dump() << "\n";
    events_.flush();
    tell(j);
  }
  void task_started(const TaskResult& r) override {
    event({{"event", "task_started"}, {"task", r.index}, {"name", r.name}});
  }
  void phase_finished(const TaskResult& r, Time T, const SearchStats& s) override {
    event({{"event", "phase_finished"},
           {"task", r.index},
           {"T", T},
           {"tests", s.tests},
           {"try_calls", s.try_calls},
           {"time_units", s.time_units}});
    show(r, T, s, true);
  }
  void progress(const TaskResult& r, Time T, const SearchStats& s) override {
    show(r, T, s, false);
    if (!opt_.on_event) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_told_ < std::chrono::milliseconds(200)) return;
    last_told_ = now;
    tell({{"event", "progress"},
          {"task", r.index},
          {"T", T},
          {"tests", s.tests},
          {"time_units", s.time_units}});
  }
  void task_finished(const TaskResult& r) override {
    clear_line();
    event({{"event", r.solved ? "solution_found" : "task_given_up"},
           {"task", r.index},
           {"name", r.name},
           {"T", r.T},
           {"search", r.search},
           {"start", r.start},
           {"new_tokens", r.new_tokens},
           {"tests", r.stats.tests},
           {"wall_s", r.wall_s}});
  }
  void frozen(Addr a_frozen, Addr a_last, size_t task) {
    event({{"event", "frozen"}, {"task", task}, {"a_frozen", a_frozen}, {"a_last", a_last}});
  }
  void set_task_count(size_t n) { n_tasks_ = n; }
  // What is asked of the run when on_event says stop (the run loop requests the search's stop).
  std::function<void()> stop_request;
  void clear_line() {
    if (opt_.progress && shown_) std::fprintf(stderr, "\r\033[K");
    shown_ = false;
  }

 private:
  void show(const TaskResult& r, Time T, const SearchStats& s, bool force) {
    if (!opt_.progress) return;
    auto now = std::chrono::steady_clock::now();
    if (!force && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    double wall = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "\r\033[Ktask %zu/%zu %s | T=%s | tests %s | units %s | %.1f s", r.index,
                 n_tasks_, r.name.c_str(), phase_text(T).c_str(),
                 si(static_cast<double>(s.tests)).c_str(),
                 si(static_cast<double>(s.time_units)).c_str(), wall);
    std::fflush(stderr);
    shown_ = true;
  }

  void tell(const nlohmann::json& j) {
    if (opt_.on_event && !opt_.on_event(j) && stop_request) stop_request();
  }

  std::ofstream events_;
  RunOptions opt_;
  size_t n_tasks_;
  std::chrono::steady_clock::time_point start_, last_{}, last_told_{};
  bool shown_ = false;
};

// A directory name made from an experiment's name: letters, digits and . _ + - are kept, anything
// else (a '/', a NUL, a newline, a space) becomes '_', so the run stays inside runs/; no leading
// '.', at most 64 characters, "run" if nothing is left.
std::string dir_name_of(const std::string& name) {
  std::string d;
  for (char c : name) {
    const bool keep =
        std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '+' || c == '-';
    d += keep ? c : '_';  // isalnum is ASCII only: oops never sets a locale
    if (d.size() == 64) break;
  }
  while (!d.empty() && d.front() == '.') d.erase(d.begin());
  return d.empty() ? "run" : d;
}

std::string new_run_dir(const std::string& name) {
  std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  const std::string base = "runs/" + dir_name_of(name) + "-" + stamp;
  std::string dir = base;
  for (int k = 2; fs::exists(dir); ++k) {
    if (k > 1000) throw Error(base + ": a thousand run directories of this second exist already");
    dir = base + "-" + std::to_string(k);
  }
  return dir;
}

// Holds an exclusive lock on a run directory while a process drives its run, so that two oops
// processes cannot write one run. flock on the directory itself: no file is created, and the
// kernel drops the lock when the process ends, however it ends (kill -9 included).
class RunLock {
 public:
  explicit RunLock(const std::string& dir) {
    fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd_ < 0) throw Error(dir + ": cannot open the run directory");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw Error(dir +
                  ": another oops process is running this run (wait for it to end, or stop it)");
    }
  }
  ~RunLock() { ::close(fd_); }
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

 private:
  int fd_ = -1;
};

Searcher* g_running = nullptr;
volatile sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) {
  g_stop_signal = sig;
  if (g_running) g_running->request_stop();
}

// SIGINT and SIGTERM stop `s` while this lives; the handlers before it are put back however the
// run ends (an error included: the Python module's own handler must come back).
class StopSignals {
 public:
  explicit StopSignals(Searcher& s) {
    g_stop_signal = 0;
    g_running = &s;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
    g_running = nullptr;
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

// Records events and checkpoints while a search runs; owns the loop over tasks.
class RunLoop : public Recorder {
 public:
  RunLoop(const Experiment& x, const std::string& dir, const RunOptions& opt)
      : Recorder(dir, opt, x.tasks().size()), x_(x), dir_(dir), opt_(opt), s_(x, this) {
    s_.set_threads(opt.threads);
    if (opt.split_fraction > 0 || opt.split_budget > 0)
      s_.set_parallel_grain(opt.split_fraction,
                            opt.split_budget > 0 ? opt.split_budget : s_.min_parallel_budget());
    s_.set_cluster(opt.cluster);
    if (opt.simulate_workers > 0) s_.set_simulated_workers(opt.simulate_workers);
    if (!opt.job_log.empty()) {
      job_log_.emplace(opt.job_log);
      s_.set_job_log([this](const SplitPhaseLog& l) { job_log_->write(l, tasks_.size() + 1); });
    }
    stop_request = [this] { s_.request_stop(); };
  }

  Searcher& searcher() { return s_; }
  nlohmann::json& tasks() { return tasks_; }

  void write_summary() { oops::write_summary(dir_, s_, tasks_); }
  void checkpoint() { write_checkpoint(dir_, x_, s_, tasks_, opt_.max_tasks); }
  void phase_finished(const TaskResult& r, Time T, const SearchStats& st) override {
    Recorder::phase_finished(r, T, st);
    checkpoint();
  }

  // Runs tasks until the sequence ends, max_tasks are done, or a stop is requested.
  void loop() {
    std::optional<StopSignals> signals;
    if (opt_.catch_signals) signals.emplace(s_);
    checkpoint();
    const size_t limit = opt_.max_tasks ? opt_.max_tasks : SIZE_MAX;
    while (!s_.finished() && tasks_.size() < limit) {
      TaskResult r;
      try {
        r = s_.solve_next();
      } catch (const std::bad_alloc&) {
        // the last checkpoint (this task's last phase boundary) stays as it was
        event({{"event", "run_failed"}, {"reason", "out of memory"}});
        throw Error(dir_ + ": out of memory in task " + std::to_string(tasks_.size() + 1) +
                    " (its last checkpoint is kept): oops resume " + dir_ +
                    " with fewer --threads, or where there is more memory");
      }
      if (r.stopped) break;
      if (r.solved) frozen(s_.model().a_frozen, s_.model().a_last, r.index);
      set_task_count(s_.task_count());  // an adaptive sequence grows as it is solved
      if (!opt_.quiet) {
        std::printf("task %2zu  %-14s %s  T=%-6s %-12s tests %-10llu units %-12lld %7.2f s  %s\n",
                    r.index, r.name.c_str(), r.solved ? "solved" : "GIVEN UP",
                    phase_text(r.T).c_str(), r.search.c_str(),
                    static_cast<unsigned long long>(r.stats.tests),
                    static_cast<long long>(r.stats.time_units), r.wall_s,
                    s_.model().lang.format(r.new_tokens).c_str());
        std::fflush(stdout);
      }
      tasks_.push_back(task_json(s_.model().lang, r));
      write_summary();
      checkpoint();
    }
    clear_line();
    if (!opt_.quiet && !x_.paper.empty()) {
      std::printf("%s", scorecard_text(score_run(x_.paper, make_summary(s_, tasks_))).c_str());
      std::fflush(stdout);
    }
    if (!opt_.quiet) print_statistics(x_, stderr);
    if (s_.stopped()) {
      checkpoint();
      event(with_split_counts({{"event", "run_stopped"}, {"tasks_solved", s_.tasks_done()}}));
      if (opt_.notices)
        std::fprintf(stderr, "oops: stopped; continue with: oops resume %s\n", dir_.c_str());
    } else {
      event(with_split_counts({{"event", "run_finished"}, {"tasks_solved", s_.tasks_done()}}));
    }
  }

 private:
  // how this process's searches were split: jobs, and those sent to other ranks (docs/cluster.md)
  nlohmann::json with_split_counts(nlohmann::json e) const {
    e["jobs"] = s_.jobs_handed_out();
    e["parts"] = s_.parts_given();
    if (opt_.cluster && opt_.cluster->several()) {
      e["ranks"] = opt_.cluster->size();
      e["jobs_to_other_ranks"] = s_.jobs_sent_away();
      e["parts_from_other_ranks"] = s_.parts_from_away();
      e["jobs_given_back_by_ranks"] = s_.jobs_given_back();
    }
    return e;
  }

  const Experiment& x_;
  std::string dir_;
  RunOptions opt_;
  Searcher s_;
  nlohmann::json tasks_ = nlohmann::json::array();
  std::optional<JobLogFile> job_log_;
};

}  // namespace

int stop_signal() { return g_stop_signal; }

namespace {

// The --tasks of the last start of the run recorded in DIR/events.jsonl (0: none recorded); lines
// that are not JSON (a write cut short by a kill) are skipped.
size_t max_tasks_started_with(const std::string& dir) {
  std::string text;
  if (!read_file_capped(dir + "/events.jsonl", kMaxRunFileBytes, &text)) return 0;
  std::istringstream in(text);
  size_t n = 0;
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json e = nlohmann::json::parse(line, nullptr, false);
    if (!e.is_object() || !e.contains("max_tasks") || !e["max_tasks"].is_number_unsigned())
      continue;
    const std::string kind = e.value("event", "");
    if (kind == "run_started" || kind == "run_restarted") n = e["max_tasks"].get<size_t>();
  }
  return n;
}

// Whether `dir` holds nothing but what a first write that was cut leaves: experiment.toml.tmp and
// the experiment's data files (written before experiment.toml), or their .tmp files. The .tmp
// files are removed; the data files are written again. A run killed between its first write's
// open and the rename of experiment.toml kept nothing else, and no command could use such a
// directory again otherwise (resume finds no experiment.toml, run a directory not empty).
bool empty_but_a_cut_write(const std::string& dir, const Experiment& x) {
  std::vector<fs::path> leftovers;
  std::error_code ec;
  for (auto e = fs::recursive_directory_iterator(dir, ec); !ec && e != fs::end(e);
       e.increment(ec)) {
    const std::string rel = fs::relative(e->path(), dir).generic_string();
    if (e->is_directory()) {
      bool holds_data = false;  // a folder of a data file's path
      for (const DataFile& f : x.data_files)
        holds_data = holds_data || fs::path(f.path).generic_string().rfind(rel + "/", 0) == 0;
      if (!holds_data) return false;
      continue;
    }
    bool cut = rel == "experiment.toml.tmp";
    for (const DataFile& f : x.data_files)
      cut = cut || rel == fs::path(f.path).generic_string() ||
            rel == fs::path(f.path).generic_string() + ".tmp";
    if (!cut) return false;
    if (rel.size() > 4 && rel.substr(rel.size() - 4) == ".tmp") leftovers.push_back(e->path());
  }
  if (ec) return false;
  for (const fs::path& p : leftovers) fs::remove(p, ec);
  return !ec;
}

}  // namespace

std::string run_experiment(const Experiment& x, const RunOptions& opt) {
  check_memory(x, estimate_memory(x, opt.threads, opt.max_tasks),
               opt.memory_budget);  // before anything is written
  std::string dir = opt.out_dir.empty() ? new_run_dir(x.name) : opt.out_dir;
  if (fs::exists(dir) && !fs::is_empty(dir) && !empty_but_a_cut_write(dir, x))
    throw Error(dir + ": already exists and is not empty (choose another --out, or oops resume " +
                dir + ")");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create (" + ec.message() + ")");
  RunLock lock(dir);
  // the data files first: a directory with experiment.toml is a run that resume can load
  for (const DataFile& f : x.data_files) {
    const fs::path p = fs::path(dir) / f.path;
    fs::create_directories(p.parent_path(), ec);
    if (ec) throw Error(p.parent_path().string() + ": cannot create (" + ec.message() + ")");
    write_file_atomic(p.string(), f.text);
  }
  write_file_atomic(dir + "/experiment.toml", x.text);

  RunLoop run(x, dir, opt);
  // max_tasks: what a resume needs if the run stops before its first checkpoint
  run.event({{"event", "run_started"},
             {"experiment", x.name},
             {"tasks", x.tasks().size()},
             {"max_tasks", opt.max_tasks}});
  run.loop();
  return dir;
}

void resume_experiment(const std::string& dir, const RunOptions& opt) {
  if (!fs::is_directory(dir)) throw Error(dir + ": no such run directory");
  const std::string copy = dir + "/experiment.toml";
  if (!fs::exists(copy)) throw Error(copy + ": missing (not a run directory?)");
  RunLock lock(dir);
  Experiment x = load_experiment(copy);
  if (!fs::exists(checkpoint_path(dir))) {
    // stopped before its first checkpoint (killed at once, or the disk was full): nothing was
    // searched that counts, so the run starts again from the experiment it holds
    RunOptions o = opt;
    if (!o.max_tasks) o.max_tasks = max_tasks_started_with(dir);
    check_memory(x, estimate_memory(x, o.threads, o.max_tasks), o.memory_budget);
    RunLoop run(x, dir, o);
    if (!opt.quiet && opt.notices)
      std::fprintf(stderr, "oops: %s has no checkpoint yet: starting its run again\n", dir.c_str());
    run.event({{"event", "run_restarted"},
               {"experiment", x.name},
               {"tasks", x.tasks().size()},
               {"max_tasks", o.max_tasks}});
    run.loop();
    return;
  }
  nlohmann::json cp = read_checkpoint(dir, x);
  RunOptions o = opt;
  if (!o.max_tasks) o.max_tasks = cp.value("max_tasks", size_t{0});  // --tasks (checked)
  check_memory(x, estimate_memory(x, o.threads, o.max_tasks), o.memory_budget);
  RunLoop run(x, dir, o);
  restore_checkpoint(run.searcher(), run.tasks(), cp, checkpoint_path(dir));
  const size_t done = run.tasks().size();
  if (run.searcher().finished() || (o.max_tasks && done >= o.max_tasks)) {
    // nothing to search: say so, and write summary.json again from the checkpoint (it may be lost)
    if (done > 0) run.write_summary();
    if (!opt.quiet && opt.notices) {
      if (run.searcher().finished())
        std::fprintf(stderr, "oops: %s: the run has finished (%zu tasks); nothing to resume\n",
                     dir.c_str(), done);
      else
        std::fprintf(stderr,
                     "oops: %s: the run has done the %zu tasks its --tasks asks for; "
                     "oops resume %s --tasks N (N > %zu) goes on\n",
                     dir.c_str(), done, dir.c_str(), done);
    }
    return;
  }
  run.event({{"event", "run_resumed"}, {"tasks_solved", run.searcher().tasks_done()}});
  run.loop();
}

}  // namespace oops
