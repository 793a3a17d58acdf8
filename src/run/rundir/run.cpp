#include "run/rundir/run.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "core/files.hpp"
#include "domains/registry.hpp"
#include "run/analysis/scorecard.hpp"
#include "run/rundir/atomic_file.hpp"
#include "run/rundir/checkpoint.hpp"
#include "run/rundir/job_log.hpp"
#include "run/rundir/memory_budget.hpp"
#include "run/rundir/scratch_dir.hpp"
#include "run/rundir/summary.hpp"
#include "run/rundir/text.hpp"
#include "search/mpi.hpp"

namespace oops {

namespace fs = std::filesystem;

namespace {

// DIR/events.jsonl, appended a line at a time; never through a link (a run directory's
// events.jsonl that links elsewhere would have the run append to the link's target).
class EventLog {
 public:
  explicit EventLog(const std::string& dir) : path_(dir + "/events.jsonl") {
    fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd_ < 0 && errno == ELOOP) throw link_refused(path_);
    if (fd_ < 0) throw Error(path_ + ": cannot write (" + std::strerror(errno) + ")");
  }
  ~EventLog() { ::close(fd_); }
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;
  void append(const std::string& line) {
    // one write: O_APPEND puts it whole at the end, so a kill cuts at most the last line. A
    // failed write (a full disk) loses the line, not the run: the checkpoints say where it stands
    const std::string text = line + "\n";
    size_t done = 0;
    while (done < text.size()) {
      const ssize_t k = ::write(fd_, text.data() + done, text.size() - done);
      if (k < 0 && errno == EINTR) continue;
      if (k <= 0) return;
      done += static_cast<size_t>(k);
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
};

class Recorder : public SearchObserver {
 public:
  Recorder(const std::string& dir, const RunOptions& opt, size_t n_tasks)
      : events_(dir), opt_(opt), n_tasks_(n_tasks) {
    start_ = std::chrono::steady_clock::now();
  }
  void event(nlohmann::json j) {
    events_.append(j.dump());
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

 public:
  // Gives j to the on_event callback only (an event written already).
  void tell(const nlohmann::json& j) {
    if (opt_.on_event && !opt_.on_event(j) && stop_request) stop_request();
  }

 private:
  EventLog events_;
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

// runs/<name>-<date>-<time>, the k-th name of this second (k = 1, 2, ...)
std::string default_run_dir(const std::string& name, int k) {
  static const std::string stamp = [] {
    std::time_t now = std::time(nullptr);
    char text[32];
    std::strftime(text, sizeof text, "%Y%m%d-%H%M%S", std::localtime(&now));
    return std::string(text);
  }();
  const std::string base = "runs/" + dir_name_of(name) + "-" + stamp;
  return k == 1 ? base : base + "-" + std::to_string(k);
}

// Holds an exclusive lock on a run directory while a process drives its run, so that two oops
// processes cannot write one run. flock on the directory itself: no file is created, and the
// kernel drops the lock when the process ends, however it ends (kill -9 included).
class RunLock {
 public:
  // Adopts the descriptor of a directory this process has locked already (ScratchDir::release).
  explicit RunLock(int locked_fd) : fd_(locked_fd) {}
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
    Parallelism p;
    p.threads = opt.threads;
    p.simulated_workers = opt.simulate_workers;
    p.split_fraction = opt.split_fraction.value_or(p.split_fraction);
    p.split_budget = opt.split_budget.value_or(p.split_budget);
    p.cluster = opt.cluster;
    s_.set_parallelism(p);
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
    ++phases_ended_;
  }
  // the tasks solved so far (a task given up and passed over, [search] unsolved, is not)
  size_t solved_count() const {
    size_t n = 0;
    for (const auto& t : tasks_) n += t.at("solved").get<bool>();
    return n;
  }
  // Whether the run, failed now, leaves anything to keep: a phase searched, or a failure for want
  // of memory, which a resume with fewer --threads or elsewhere gets past
  bool worth_keeping() const { return phases_ended_ > 0 || out_of_memory_; }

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
        out_of_memory_ = true;
        throw Error(dir_ + ": out of memory in task " + std::to_string(tasks_.size() + 1) +
                    " (its last checkpoint is kept): oops resume " + dir_ +
                    " with fewer --threads, or where there is more memory");
      }
      if (r.stopped) break;
      if (r.solved) frozen(s_.model().a_frozen, s_.model().a_last, r.index);
      set_task_count(s_.task_count());  // an adaptive sequence grows as it is solved
      if (!opt_.quiet) {
        std::string held = held_out_text(r.held_out_passed, r.held_out_total);
        if (r.whole_failed > 0)
          held += (held.empty() ? "" : "; ") + std::string("fails ") +
                  std::to_string(r.whole_failed) + " of its examples when run whole";
        std::printf(
            "task %2zu  %-14s %s  T=%-6s %-12s tests %-10llu units %-12lld %7.2f s  %s%s%s\n",
            r.index, r.name.c_str(), r.solved ? "solved" : "GIVEN UP", phase_text(r.T).c_str(),
            r.search.c_str(), static_cast<unsigned long long>(r.stats.tests),
            static_cast<long long>(r.stats.time_units), r.wall_s,
            s_.model().lang.format(r.new_tokens).c_str(), held.empty() ? "" : "  ", held.c_str());
        std::fflush(stdout);
      }
      tasks_.push_back(task_json(s_.model().lang, r));
      write_summary();
      checkpoint();
    }
    clear_line();
    if (const std::string g = generalization_text(tasks_); !opt_.quiet && !g.empty())
      std::printf("%s\n", g.c_str());
    if (!opt_.quiet && !x_.paper.empty()) {
      std::printf("%s", scorecard_text(score_run(x_.paper, make_summary(s_, tasks_))).c_str());
      std::fflush(stdout);
    }
    if (!opt_.quiet) print_statistics(x_, stderr);
    if (s_.stopped()) {
      checkpoint();
      event(with_split_counts({{"event", "run_stopped"}, {"tasks_solved", solved_count()}}));
      if (opt_.notices)
        std::fprintf(stderr, "oops: stopped; continue with: oops resume %s\n", dir_.c_str());
    } else {
      event(with_split_counts({{"event", "run_finished"}, {"tasks_solved", solved_count()}}));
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
  size_t phases_ended_ = 0;
  bool out_of_memory_ = false;
};

}  // namespace

int stop_signal() { return g_stop_signal; }

namespace {

// The --tasks of the last start of the run recorded in DIR/events.jsonl (0: none recorded); lines
// that are not JSON (a write cut short by a kill) are skipped, but a start whose max_tasks is no
// count is an error: taken as "no limit", it would run on past what was asked.
size_t max_tasks_started_with(const std::string& dir) {
  const std::string path = dir + "/events.jsonl";
  std::string text;
  if (!read_file_capped(path, kMaxRunFileBytes, &text, Links::REFUSE)) return 0;
  std::istringstream in(text);
  size_t n = 0, line_number = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    const nlohmann::json e = nlohmann::json::parse(line, nullptr, false);
    if (!e.is_object() || !e.contains("event") || !e["event"].is_string()) continue;
    const std::string kind = e["event"].get<std::string>();
    if (kind != "run_started" && kind != "run_restarted") continue;
    try {
      n = exact_integer<size_t>(e.contains("max_tasks") ? e["max_tasks"] : nlohmann::json(),
                                "max_tasks");
    } catch (const Error& err) {
      throw Error(path + ":" + std::to_string(line_number) + ": " + kind + ": " + err.what());
    }
  }
  return n;
}

// A new run directory, made whole: its data files, experiment.toml and events.jsonl with the
// `start` event are written in a locked
// ScratchDir beside it, which is then renamed to `dir` (absent or empty). So no instant leaves a
// `dir` that neither resume nor a new run can take: before the rename there is no run there, after
// it there is one that resume continues (or starts again, before its first checkpoint). Two
// processes that make one `dir` at once: the first rename wins; the other is refused (or, for a
// default name, takes the next). Returns the directory's path and its lock.
std::pair<std::string, std::unique_ptr<RunLock>> make_run_dir(const Experiment& x,
                                                              const std::string& out_dir,
                                                              const nlohmann::json& start) {
  const bool named = !out_dir.empty();
  std::string dir = named ? out_dir : default_run_dir(x.name, 1);
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  const auto refused = [&] {
    return Error(dir + ": already exists and is not empty (choose another --out, or oops resume " +
                 dir + ")");
  };
  std::error_code ec;
  // refused before anything is written (the rename would refuse it too, after the writes)
  if (named) {
    const fs::file_status st = fs::symlink_status(dir, ec);
    if (fs::is_symlink(st))
      throw Error(dir + ": is a symbolic link (give the folder it points to as --out)");
    if (fs::exists(st) && !fs::is_directory(st))
      throw Error(dir + ": exists and is not a directory");
    if (fs::is_directory(st) && !fs::is_empty(dir, ec)) throw refused();
  }
  const std::string parent = fs::path(dir).parent_path().string();
  if (!parent.empty()) {
    fs::create_directories(parent, ec);
    if (ec) throw Error(parent + ": cannot create (" + ec.message() + ")");
  }
  ScratchDir scratch(parent.empty() ? "." : parent, ".oops-new-");
  for (const DataFile& f : x.data_files) {
    const fs::path p = fs::path(scratch.path()) / f.path;
    fs::create_directories(p.parent_path(), ec);
    if (ec) throw Error(p.parent_path().string() + ": cannot create (" + ec.message() + ")");
    write_file_atomic(p.string(), f.text);
  }
  write_file_atomic(scratch.path() + "/experiment.toml", x.text);
  write_file_atomic(scratch.path() + "/events.jsonl", start.dump() + "\n");
  for (int k = 2; !scratch.move_to(dir); ++k) {
    if (named) throw refused();
    if (k > 1000) throw Error(dir + ": a thousand run directories of this second exist already");
    dir = default_run_dir(x.name, k);
  }
  return {dir, std::make_unique<RunLock>(scratch.release())};
}

// What can fail as the first task starts fails here, before anything is written: a domain's
// world for its first instance (a robot that does not land and rest, or that explodes).
void check_first_task(const Experiment& x) {
  const std::vector<Task> tasks = x.tasks();
  if (tasks.empty()) return;
  x.families[tasks.front().family].domain->make_world(tasks.front().instance);
}

}  // namespace

std::string run_experiment(const Experiment& x, const RunOptions& opt) {
  check_memory(x, estimate_memory(x, opt.threads, opt.max_tasks),
               opt.memory_budget);  // before anything is written
  check_first_task(x);
  std::error_code ec;
  const bool existed = !opt.out_dir.empty() && fs::is_directory(opt.out_dir, ec);
  // max_tasks: what a resume needs if the run stops before its first checkpoint; in events.jsonl
  // from the instant the directory exists
  const nlohmann::json start = {{"event", "run_started"},
                                {"experiment", x.name},
                                {"tasks", x.tasks().size()},
                                {"max_tasks", opt.max_tasks}};
  auto [dir, lock] = make_run_dir(x, opt.out_dir, start);
  std::optional<RunLoop> run;
  try {
    run.emplace(x, dir, opt);
    run->tell(start);  // written already, with the directory
    run->loop();
  } catch (...) {
    // a run that failed before its first phase ended searched nothing worth keeping: what it
    // made goes, as if the command had failed before it began
    if (!run || !run->worth_keeping()) {
      run.reset();
      fs::remove_all(dir, ec);
      if (existed) fs::create_directory(dir, ec);
    }
    throw;
  }
  return dir;
}

void resume_experiment(const std::string& dir, const RunOptions& opt) {
  if (!fs::is_directory(dir)) throw Error(dir + ": no such run directory");
  const std::string copy = path_below(dir, "experiment.toml");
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
  run.event({{"event", "run_resumed"}, {"tasks_solved", run.solved_count()}});
  run.loop();
}

}  // namespace oops
