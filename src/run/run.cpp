#include "run/run.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/files.hpp"
#include "core/hash.hpp"
#include "domains/registry.hpp"
#include "run/memory_budget.hpp"
#include "run/scorecard.hpp"

namespace oops {

namespace fs = std::filesystem;

void write_file_atomic(const std::string& path, const std::string& text) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw Error(path + ": is a directory (give a file name)");
  const std::string tmp = path + ".tmp";
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(tmp + ": cannot write (" + std::strerror(errno) + ")");
  // a failure removes the half-written copy: the file at `path` stays as it was
  auto fail = [&](const std::string& what) {
    const std::string why = std::strerror(errno);
    if (fd >= 0) ::close(fd);
    ::unlink(tmp.c_str());
    throw Error(what + " (" + why + ")");
  };
  size_t done = 0;
  while (done < text.size()) {
    ssize_t k = ::write(fd, text.data() + done, text.size() - done);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) fail(tmp + ": write failed");
    done += static_cast<size_t>(k);
  }
  if (::fsync(fd) != 0) fail(tmp + ": write failed");
  const int closed = ::close(fd);
  fd = -1;
  if (closed != 0) fail(tmp + ": write failed");
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail(path + ": cannot replace");
}

namespace {

std::string phase_text(Time T) {
  int k = 0;
  while ((Time{1} << k) < T) ++k;
  return "2^" + std::to_string(k);
}

std::string si(double v) {
  char buf[32];
  if (v < 1e4)
    std::snprintf(buf, sizeof buf, "%.0f", v);
  else if (v < 1e6)
    std::snprintf(buf, sizeof buf, "%.1fk", v / 1e3);
  else if (v < 1e9)
    std::snprintf(buf, sizeof buf, "%.1fM", v / 1e6);
  else
    std::snprintf(buf, sizeof buf, "%.2fG", v / 1e9);
  return buf;
}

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

  std::ofstream events_;
  RunOptions opt_;
  size_t n_tasks_;
  std::chrono::steady_clock::time_point start_, last_{};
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

}  // namespace

nlohmann::json task_json(const Language& lang, const TaskResult& r) {
  nlohmann::json j = {
      {"index", r.index},
      {"name", r.name},
      {"family", r.task.family},
      {"instance", r.task.instance},
      {"solved", r.solved},
      {"T", r.T},
      {"search", r.solved ? nlohmann::json(r.search) : nlohmann::json(nullptr)},
      {"start", r.start},
      {"program", lang.format(r.program)},
      {"new_tokens", lang.format(r.new_tokens)},
      {"tests", r.stats.tests},
      {"try_calls", r.stats.try_calls},
      {"instructions", r.stats.instructions},
      {"time_units", r.stats.time_units},
      {"work", {{"instructions", r.work.instructions}, {"time_units", r.work.time_units}}},
      {"wall_s", r.wall_s}};
  // the domain's results (moves, distances, ...) sit beside the common fields
  if (r.results.is_object())
    for (const auto& [k, v] : r.results.items())
      if (!j.contains(k)) j[k] = v;
  return j;
}

nlohmann::json make_summary(const Searcher& s, const nlohmann::json& tasks) {
  const Experiment& x = s.experiment();
  const Model& m = s.model();
  SearchStats total;
  Work work;
  double wall = 0;
  for (const auto& t : tasks) {
    total.tests += t.at("tests").get<uint64_t>();
    total.try_calls += t.at("try_calls").get<uint64_t>();
    total.instructions += t.at("instructions").get<uint64_t>();
    total.time_units += t.at("time_units").get<Time>();
    // a summary written before `work` was reported: the work is what was counted
    work.instructions += t.contains("work") ? t["work"].at("instructions").get<uint64_t>()
                                            : t.at("instructions").get<uint64_t>();
    work.time_units += t.contains("work") ? t["work"].at("time_units").get<Time>()
                                          : t.at("time_units").get<Time>();
    wall += t.at("wall_s").get<double>();
  }
  // the frozen code, program by program
  nlohmann::json code = nlohmann::json::array();
  for (const DeclaredProgram& d : m.lang.declared())
    code.push_back({{"kind", "declared"},
                    {"name", d.name},
                    {"start", d.start},
                    {"end", d.end},
                    {"text", m.lang.format(d.body)}});
  for (size_t k = 0; k < m.discovered.size(); ++k) {
    const Program& p = m.discovered[k];
    std::vector<Token> body(m.code.begin() + p.start, m.code.begin() + p.end + 1);
    code.push_back({{"kind", "discovered"},
                    {"name", "q^" + std::to_string(k + 1)},
                    {"start", p.start},
                    {"end", p.end},
                    {"text", m.lang.format(body)}});
  }
  nlohmann::json exp = {
      {"name", x.name},
      {"description", x.description},
      {"variant", x.search.variant == Variant::UNIVERSAL ? "universal" : "newest"},
      {"incremental", x.search.incremental},
      {"tokens", m.lang.n_tokens()},
      {"task_count", s.task_count()}};
  // the domains' options (e.g. which robot model), where an experiment gives any
  nlohmann::json options = nlohmann::json::array();
  bool any_options = false;
  for (const TaskFamily& f : x.families) {
    options.push_back(f.options);
    any_options = any_options || !f.options.empty();
  }
  if (any_options) exp["options"] = options;
  return {{"experiment", exp},
          {"tasks", tasks},
          {"totals",
           {{"tasks_solved", s.tasks_done()},
            {"tests", total.tests},
            {"try_calls", total.try_calls},
            {"instructions", total.instructions},
            {"time_units", total.time_units},
            {"work", {{"instructions", work.instructions}, {"time_units", work.time_units}}},
            {"wall_s", wall}}},
          {"a_frozen", m.a_frozen},
          {"a_last", m.a_last},
          {"frozen_code", code}};
}

namespace {

constexpr int kCheckpointVersion = 1;

// The domains' statistics (Domain::statistics: caches and the like), which may differ between
// runs of the same experiment, beside the summary's deterministic fields. A report name that
// two families give is suffixed with the later family's number.
void add_statistics(nlohmann::json& summary, const Experiment& x) {
  for (size_t f = 0; f < x.families.size(); ++f) {
    bool seen = false;  // families that share a domain object share its statistics
    for (size_t g = 0; g < f; ++g) seen = seen || x.families[g].domain == x.families[f].domain;
    if (seen) continue;
    const nlohmann::json st = x.families[f].domain->statistics();
    if (!st.is_object()) continue;
    for (const auto& [k, v] : st.items())
      summary[summary.contains(k) ? k + "_" + std::to_string(f + 1) : k] = v;
  }
}

// One line per report of add_statistics, e.g. "physics_cache: hits 10, hit_rate 83.3%, ...".
void print_statistics(const Experiment& x, std::FILE* out) {
  nlohmann::json reports = nlohmann::json::object();
  add_statistics(reports, x);
  for (const auto& [name, report] : reports.items()) {
    std::string line = name;
    line += ':';
    if (!report.is_object()) {
      line += ' ';
      line += report.dump();
    } else
      for (const auto& [k, v] : report.items()) {
        line += line.back() == ':' ? " " : ", ";
        line += k;
        line += ' ';
        char buf[32];
        if (v.is_number_float() && k.ends_with("rate"))
          std::snprintf(buf, sizeof buf, "%.1f%%", 100 * v.get<double>());
        else if (v.is_number_float())
          std::snprintf(buf, sizeof buf, "%g", v.get<double>());
        line += v.is_number_float() ? std::string(buf) : v.dump();
      }
    std::fprintf(out, "%s\n", line.c_str());
  }
}

nlohmann::json stats_json(const SearchStats& s) {
  return {{"try_calls", s.try_calls},
          {"tests", s.tests},
          {"instructions", s.instructions},
          {"time_units", s.time_units}};
}

SearchStats stats_from(const nlohmann::json& j) {
  return {j.at("try_calls").get<uint64_t>(), j.at("tests").get<uint64_t>(),
          j.at("instructions").get<uint64_t>(), j.at("time_units").get<Time>()};
}

nlohmann::json checkpoint_json(const Experiment& x, const Searcher& s, const nlohmann::json& tasks,
                               size_t max_tasks) {
  const SearchState st = s.state();
  nlohmann::json discovered = nlohmann::json::array(), task_list = nlohmann::json::array();
  for (const Program& p : st.discovered) discovered.push_back({p.start, p.end});
  for (const Task& t : st.tasks) task_list.push_back({t.family, t.instance});
  nlohmann::json body = {
      {"format", "oops-checkpoint"},
      {"version", kCheckpointVersion},
      {"experiment", x.name},
      {"experiment_hash", hex64(fnv1a(x.text))},
      {"max_tasks", max_tasks},
      {"search",
       {{"code", st.code},
        {"a_frozen", st.a_frozen},
        {"a_last", st.a_last},
        {"discovered", discovered},
        {"tasks", task_list},
        {"next", st.next},
        {"stats", stats_json(st.stats)},
        {"in_task", st.in_task},
        {"next_phase", st.next_phase},
        {"task_stats", stats_json(st.task_stats)},
        {"task_work",
         {{"instructions", st.task_work.instructions}, {"time_units", st.task_work.time_units}}},
        {"task_wall_s", st.task_wall_s}}},
      {"results", tasks}};
  body["checksum"] = hex64(fnv1a(body.dump()));
  return body;
}

// Reads and checks a checkpoint; returns its body (without the checksum).
nlohmann::json read_checkpoint(const std::string& path, const Experiment& x) {
  std::string text;
  if (!read_file_capped(path, kMaxRunFileBytes, &text))
    throw Error(path + ": cannot read (no checkpoint: was this run started by oops run?)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception&) {
    throw Error(path + ": corrupted (not valid JSON)");
  }
  if (!j.is_object() || !j.contains("checksum") || !j["checksum"].is_string())
    throw Error(path + ": corrupted (no checksum)");
  const std::string sum = j["checksum"];
  j.erase("checksum");
  if (hex64(fnv1a(j.dump())) != sum) throw Error(path + ": corrupted (checksum mismatch)");
  if (j.value("format", "") != "oops-checkpoint") throw Error(path + ": not an oops checkpoint");
  if (j.value("version", 0) != kCheckpointVersion)
    throw Error(path + ": checkpoint format version " + std::to_string(j.value("version", 0)) +
                ", this oops reads version " + std::to_string(kCheckpointVersion));
  if (j.value("experiment", "") != x.name || j.value("experiment_hash", "") != hex64(fnv1a(x.text)))
    throw Error(path + ": checkpoint of another experiment (" +
                j.value("experiment", std::string("?")) + ") or of a changed experiment file");
  return j;
}

SearchState state_from(const nlohmann::json& j) {
  SearchState st;
  st.code = j.at("code").get<std::vector<Token>>();
  st.a_frozen = j.at("a_frozen").get<Addr>();
  st.a_last = j.at("a_last").get<Addr>();
  for (const auto& p : j.at("discovered"))
    st.discovered.push_back({p.at(0).get<Addr>(), p.at(1).get<Addr>()});
  for (const auto& t : j.at("tasks"))
    st.tasks.push_back({t.at(0).get<size_t>(), t.at(1).get<int64_t>()});
  st.next = j.at("next").get<size_t>();
  st.stats = stats_from(j.at("stats"));
  st.in_task = j.at("in_task").get<bool>();
  st.next_phase = j.at("next_phase").get<int>();
  st.task_stats = stats_from(j.at("task_stats"));
  // a checkpoint written before `work` was reported: the work is what was counted
  st.task_work = {st.task_stats.instructions, st.task_stats.time_units};
  if (j.contains("task_work"))
    st.task_work = {j["task_work"].at("instructions").get<uint64_t>(),
                    j["task_work"].at("time_units").get<Time>()};
  st.task_wall_s = j.at("task_wall_s").get<double>();
  return st;
}

Searcher* g_running = nullptr;
volatile sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) {
  g_stop_signal = sig;
  if (g_running) g_running->request_stop();
}

// Records events and checkpoints while a search runs; owns the loop over tasks.
class RunLoop : public Recorder {
 public:
  RunLoop(const Experiment& x, const std::string& dir, const RunOptions& opt)
      : Recorder(dir, opt, x.tasks().size()), x_(x), dir_(dir), opt_(opt), s_(x, this) {
    s_.set_threads(opt.threads);
  }

  Searcher& searcher() { return s_; }
  nlohmann::json& tasks() { return tasks_; }

  void write_summary() {
    nlohmann::json summary = make_summary(s_, tasks_);
    add_statistics(summary, x_);
    write_file_atomic(dir_ + "/summary.json", summary.dump(2) + "\n");
  }

  void checkpoint() {
    write_file_atomic(dir_ + "/checkpoint.json",
                      checkpoint_json(x_, s_, tasks_, opt_.max_tasks).dump() + "\n");
  }
  void phase_finished(const TaskResult& r, Time T, const SearchStats& st) override {
    Recorder::phase_finished(r, T, st);
    checkpoint();
  }

  // Runs tasks until the sequence ends, max_tasks are done, or a stop is requested.
  void loop() {
    struct sigaction old_int {
    }, old_term{};
    if (opt_.catch_signals) {
      g_stop_signal = 0;
      g_running = &s_;
      struct sigaction sa {};
      sa.sa_handler = on_stop_signal;
      sigemptyset(&sa.sa_mask);
      sigaction(SIGINT, &sa, &old_int);
      sigaction(SIGTERM, &sa, &old_term);
    }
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
      event({{"event", "run_stopped"}, {"tasks_solved", s_.tasks_done()}});
      std::fprintf(stderr, "oops: stopped; continue with: oops resume %s\n", dir_.c_str());
    } else {
      event({{"event", "run_finished"}, {"tasks_solved", s_.tasks_done()}});
    }
    if (opt_.catch_signals) {
      sigaction(SIGINT, &old_int, nullptr);
      sigaction(SIGTERM, &old_term, nullptr);
      g_running = nullptr;
    }
  }

 private:
  const Experiment& x_;
  std::string dir_;
  RunOptions opt_;
  Searcher s_;
  nlohmann::json tasks_ = nlohmann::json::array();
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

}  // namespace

std::string run_experiment(const Experiment& x, const RunOptions& opt) {
  check_memory(x, estimate_memory(x, opt.threads, opt.max_tasks),
               opt.memory_budget);  // before anything is written
  std::string dir = opt.out_dir.empty() ? new_run_dir(x.name) : opt.out_dir;
  if (fs::exists(dir) && !fs::is_empty(dir))
    throw Error(dir + ": already exists and is not empty (choose another --out, or oops resume " +
                dir + ")");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create (" + ec.message() + ")");
  RunLock lock(dir);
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
  const std::string cp_path = dir + "/checkpoint.json";
  if (!fs::exists(cp_path)) {
    // stopped before its first checkpoint (killed at once, or the disk was full): nothing was
    // searched that counts, so the run starts again from the experiment it holds
    RunOptions o = opt;
    if (!o.max_tasks) o.max_tasks = max_tasks_started_with(dir);
    check_memory(x, estimate_memory(x, o.threads, o.max_tasks), o.memory_budget);
    RunLoop run(x, dir, o);
    if (!opt.quiet)
      std::fprintf(stderr, "oops: %s has no checkpoint yet: starting its run again\n", dir.c_str());
    run.event({{"event", "run_restarted"},
               {"experiment", x.name},
               {"tasks", x.tasks().size()},
               {"max_tasks", o.max_tasks}});
    run.loop();
    return;
  }
  nlohmann::json cp = read_checkpoint(cp_path, x);
  RunOptions o = opt;
  if (!o.max_tasks) o.max_tasks = cp.value("max_tasks", size_t{0});  // the run's own --tasks
  check_memory(x, estimate_memory(x, o.threads, o.max_tasks), o.memory_budget);
  RunLoop run(x, dir, o);
  try {
    run.searcher().restore(state_from(cp.at("search")));
    run.tasks() = cp.at("results");
    if (!run.tasks().is_array() || run.tasks().size() > run.searcher().tasks_done() + 1)
      throw Error("results do not match the search state");
    make_summary(run.searcher(), run.tasks());  // every field a summary reads, of its type
  } catch (const nlohmann::json::exception& e) {
    throw Error(dir + "/checkpoint.json: incomplete (" + e.what() + ")");
  } catch (const Error& e) {
    throw Error(dir + "/checkpoint.json: " + e.what());
  }
  const size_t done = run.tasks().size();
  if (run.searcher().finished() || (o.max_tasks && done >= o.max_tasks)) {
    // nothing to search: say so, and write summary.json again from the checkpoint (it may be lost)
    if (done > 0) run.write_summary();
    if (!opt.quiet) {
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

nlohmann::json read_summary(const std::string& dir) {
  const std::string path = dir + "/summary.json";
  if (!fs::is_directory(dir)) throw Error(dir + ": no such run directory");
  std::string text;
  if (!read_file_capped(path, kMaxRunFileBytes, &text))
    throw Error(path + ": cannot read (not a run directory, or no task finished yet?)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw Error(path + ": malformed (" + e.what() + ")");
  }
  // the fields every reader relies on; the rest is checked where it is read
  if (!j.is_object() || !j.contains("experiment") || !j["experiment"].is_object() ||
      !j.contains("tasks") || !j["tasks"].is_array())
    throw Error(path + ": incomplete (no 'experiment' object or 'tasks' array)");
  return j;
}

void show_run(const std::string& dir, std::FILE* out) {
  nlohmann::json j = read_summary(dir);
  // the published facts from the run's own copy of its experiment, read before anything is
  // printed, so that a broken copy prints nothing but its error
  const std::string copy = dir + "/experiment.toml";
  const bool has_copy = fs::exists(copy);
  const std::vector<PaperFact> facts =
      has_copy ? load_experiment(copy).paper : std::vector<PaperFact>{};
  try {
    const std::string scorecard = scorecard_text(score_run(facts, j));
    std::fprintf(out, "%s: %s\n", j.at("experiment").at("name").get<std::string>().c_str(),
                 j.at("experiment").at("description").get<std::string>().c_str());
    std::fprintf(out, "%3s  %-14s %-6s %-6s %-12s %5s %12s %14s %9s  %s\n", "#", "task", "solved",
                 "T", "search", "start", "tests", "time units", "wall s", "new tokens");
    for (const auto& t : j.at("tasks")) {
      std::fprintf(out, "%3d  %-14s %-6s %-6s %-12s %5lld %12llu %14lld %9.2f  %s\n",
                   t.at("index").get<int>(), t.at("name").get<std::string>().c_str(),
                   t.at("solved").get<bool>() ? "yes" : "NO",
                   phase_text(t.at("T").get<Time>()).c_str(),
                   t.at("search").is_null() ? "-" : t.at("search").get<std::string>().c_str(),
                   static_cast<long long>(t.at("start").get<Addr>()),
                   static_cast<unsigned long long>(t.at("tests").get<uint64_t>()),
                   static_cast<long long>(t.at("time_units").get<Time>()),
                   t.at("wall_s").get<double>(), t.at("new_tokens").get<std::string>().c_str());
    }
    const auto& tot = j.at("totals");
    std::fprintf(out, "solved %d tasks; %llu tests, %lld time units, %.2f s\nfrozen code:\n",
                 tot.at("tasks_solved").get<int>(),
                 static_cast<unsigned long long>(tot.at("tests").get<uint64_t>()),
                 static_cast<long long>(tot.at("time_units").get<Time>()),
                 tot.at("wall_s").get<double>());
    for (const auto& p : j.at("frozen_code"))
      std::fprintf(out, "  %-8s %3lld-%-3lld %s\n", p.at("name").get<std::string>().c_str(),
                   static_cast<long long>(p.at("start").get<Addr>()),
                   static_cast<long long>(p.at("end").get<Addr>()),
                   p.at("text").get<std::string>().c_str());
    if (!has_copy) std::fprintf(out, "(no %s: nothing to compare with the paper)\n", copy.c_str());
    std::fprintf(out, "%s", scorecard.c_str());
  } catch (const nlohmann::json::exception& e) {
    throw Error(dir + "/summary.json: incomplete (" + e.what() + ")");
  }
}

}  // namespace oops
