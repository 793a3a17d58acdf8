#include "run/run.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace oops {

namespace fs = std::filesystem;

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw Error(tmp + ": cannot write");
  size_t done = 0;
  while (done < text.size()) {
    ssize_t k = ::write(fd, text.data() + done, text.size() - done);
    if (k <= 0) {
      ::close(fd);
      throw Error(tmp + ": write failed");
    }
    done += static_cast<size_t>(k);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) throw Error(tmp + ": write failed");
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw Error(path + ": cannot replace");
}

namespace {

std::string phase_text(Time T) {
  int k = 0;
  while ((Time{1} << k) < T) ++k;
  return "2^" + std::to_string(k);
}

std::string si(double v) {
  char buf[32];
  if (v < 1e4) std::snprintf(buf, sizeof buf, "%.0f", v);
  else if (v < 1e6) std::snprintf(buf, sizeof buf, "%.1fk", v / 1e3);
  else if (v < 1e9) std::snprintf(buf, sizeof buf, "%.1fM", v / 1e6);
  else std::snprintf(buf, sizeof buf, "%.2fG", v / 1e9);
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
    event({{"event", "phase_finished"}, {"task", r.index}, {"T", T}, {"tests", s.tests},
           {"try_calls", s.try_calls}, {"time_units", s.time_units}});
    show(r, T, s, true);
  }
  void progress(const TaskResult& r, Time T, const SearchStats& s) override { show(r, T, s, false); }
  void task_finished(const TaskResult& r) override {
    clear_line();
    event({{"event", r.solved ? "solution_found" : "task_given_up"}, {"task", r.index},
           {"name", r.name}, {"T", r.T}, {"search", r.search}, {"start", r.start},
           {"new_tokens", r.new_tokens}, {"tests", r.stats.tests}, {"wall_s", r.wall_s}});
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
                 n_tasks_, r.name.c_str(), phase_text(T).c_str(), si(static_cast<double>(s.tests)).c_str(),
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

std::string new_run_dir(const std::string& name) {
  std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  std::string base = "runs/" + name + "-" + stamp;
  std::string dir = base;
  for (int k = 2; fs::exists(dir); ++k) dir = base + "-" + std::to_string(k);
  return dir;
}

}  // namespace

nlohmann::json task_json(const Language& lang, const TaskResult& r) {
  nlohmann::json j = {{"index", r.index},
                      {"name", r.name},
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
                      {"wall_s", r.wall_s}};
  if (!r.results.is_null()) j["results"] = r.results;
  return j;
}

nlohmann::json make_summary(const Searcher& s, const std::vector<TaskResult>& results) {
  const Experiment& x = s.experiment();
  const Model& m = s.model();
  nlohmann::json tasks = nlohmann::json::array();
  SearchStats total;
  double wall = 0;
  for (const TaskResult& r : results) {
    tasks.push_back(task_json(m.lang, r));
    total.tests += r.stats.tests;
    total.try_calls += r.stats.try_calls;
    total.instructions += r.stats.instructions;
    total.time_units += r.stats.time_units;
    wall += r.wall_s;
  }
  // the frozen code, program by program
  nlohmann::json code = nlohmann::json::array();
  for (const DeclaredProgram& d : m.lang.declared())
    code.push_back({{"kind", "declared"}, {"name", d.name}, {"start", d.start}, {"end", d.end},
                    {"text", m.lang.format(d.body)}});
  for (size_t k = 0; k < m.discovered.size(); ++k) {
    const Program& p = m.discovered[k];
    std::vector<Token> body(m.code.begin() + p.start, m.code.begin() + p.end + 1);
    code.push_back({{"kind", "discovered"}, {"name", "q^" + std::to_string(k + 1)}, {"start", p.start},
                    {"end", p.end}, {"text", m.lang.format(body)}});
  }
  nlohmann::json exp = {{"name", x.name}, {"description", x.description}, {"file", fs::path(x.path).filename().string()},
                        {"variant", x.search.variant == Variant::UNIVERSAL ? "universal" : "newest"},
                        {"incremental", x.search.incremental}, {"tokens", m.lang.n_tokens()},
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
          {"totals", {{"tasks_solved", s.tasks_done()}, {"tests", total.tests}, {"try_calls", total.try_calls},
                      {"instructions", total.instructions}, {"time_units", total.time_units}, {"wall_s", wall}}},
          {"a_frozen", m.a_frozen},
          {"a_last", m.a_last},
          {"frozen_code", code}};
}

std::string run_experiment(const Experiment& x, const RunOptions& opt) {
  std::string dir = opt.out_dir.empty() ? new_run_dir(x.name) : opt.out_dir;
  if (fs::exists(dir) && !fs::is_empty(dir))
    throw Error(dir + ": already exists and is not empty (choose another --out)");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create (" + ec.message() + ")");

  Searcher probe_sizes(x);  // cheap: only to know the task count for the display
  Recorder rec(dir, opt, probe_sizes.task_count());
  Searcher s(x, &rec);
  rec.event({{"event", "run_started"}, {"experiment", x.name}, {"tasks", s.task_count()}});
  std::vector<TaskResult> results;
  // an adaptive task sequence grows as it is solved, so the count is read again after each task
  while (!s.finished() && (opt.max_tasks == 0 || results.size() < opt.max_tasks)) {
    TaskResult r = s.solve_next();
    if (r.solved) rec.frozen(s.model().a_frozen, s.model().a_last, r.index);
    rec.set_task_count(s.task_count());
    if (!opt.quiet) {
      std::printf("task %2zu  %-14s %s  T=%-6s %-12s tests %-10llu units %-12lld %7.2f s  %s\n", r.index,
                  r.name.c_str(), r.solved ? "solved" : "GIVEN UP", phase_text(r.T).c_str(), r.search.c_str(),
                  static_cast<unsigned long long>(r.stats.tests), static_cast<long long>(r.stats.time_units),
                  r.wall_s, s.model().lang.format(r.new_tokens).c_str());
      std::fflush(stdout);
    }
    results.push_back(std::move(r));
    write_file_atomic(dir + "/summary.json", make_summary(s, results).dump(2) + "\n");
  }
  rec.clear_line();
  rec.event({{"event", "run_finished"}, {"tasks_solved", s.tasks_done()}});
  return dir;
}

void show_run(const std::string& dir, std::FILE* out) {
  std::ifstream in(dir + "/summary.json");
  if (!in) throw Error(dir + "/summary.json: cannot read (not a run directory?)");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw Error(dir + "/summary.json: malformed (" + e.what() + ")");
  }
  try {
    std::fprintf(out, "%s: %s\n", j.at("experiment").at("name").get<std::string>().c_str(),
                 j.at("experiment").at("description").get<std::string>().c_str());
    std::fprintf(out, "%3s  %-14s %-6s %-6s %-12s %5s %12s %14s %9s  %s\n", "#", "task", "solved", "T",
                 "search", "start", "tests", "time units", "wall s", "new tokens");
    for (const auto& t : j.at("tasks")) {
      std::fprintf(out, "%3d  %-14s %-6s %-6s %-12s %5lld %12llu %14lld %9.2f  %s\n", t.at("index").get<int>(),
                   t.at("name").get<std::string>().c_str(), t.at("solved").get<bool>() ? "yes" : "NO",
                   phase_text(t.at("T").get<Time>()).c_str(),
                   t.at("search").is_null() ? "-" : t.at("search").get<std::string>().c_str(),
                   static_cast<long long>(t.at("start").get<Addr>()),
                   static_cast<unsigned long long>(t.at("tests").get<uint64_t>()),
                   static_cast<long long>(t.at("time_units").get<Time>()), t.at("wall_s").get<double>(),
                   t.at("new_tokens").get<std::string>().c_str());
    }
    const auto& tot = j.at("totals");
    std::fprintf(out, "solved %d tasks; %llu tests, %lld time units, %.2f s\nfrozen code:\n",
                 tot.at("tasks_solved").get<int>(), static_cast<unsigned long long>(tot.at("tests").get<uint64_t>()),
                 static_cast<long long>(tot.at("time_units").get<Time>()), tot.at("wall_s").get<double>());
    for (const auto& p : j.at("frozen_code"))
      std::fprintf(out, "  %-8s %3lld-%-3lld %s\n", p.at("name").get<std::string>().c_str(),
                   static_cast<long long>(p.at("start").get<Addr>()), static_cast<long long>(p.at("end").get<Addr>()),
                   p.at("text").get<std::string>().c_str());
  } catch (const nlohmann::json::exception& e) {
    throw Error(dir + "/summary.json: incomplete (" + e.what() + ")");
  }
}

}  // namespace oops
