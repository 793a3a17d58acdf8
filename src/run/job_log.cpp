#include "run/job_log.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/files.hpp"
#include "run/text.hpp"
#include "search/merge.hpp"
#include "search/scaling.hpp"

namespace oops {

using nlohmann::json;

json job_log_json(const SplitPhaseLog& l, size_t task) {
  json jobs = json::array();
  for (const JobCost& j : l.jobs)
    jobs.push_back({j.units, j.instructions, j.tests, j.wall_s, j.released_units, j.released_wall_s,
                    j.finished ? 1 : 0, j.part ? 1 : 0});
  return {{"task", task},
          {"T", l.T},
          {"root", l.root},
          {"P", l.P},
          {"split", l.split},
          {"executors", l.executors},
          {"solved", l.solved},
          {"solved_job", l.solved_job == kNoJob ? json() : json(l.solved_job)},
          {"coordinator",
           {{"try_calls", l.coordinator.try_calls},
            {"units", l.coordinator.time_units},
            {"instructions", l.coordinator.instructions},
            {"tests", l.coordinator.tests},
            {"wall_s", l.coordinator_wall_s}}},
          {"wall_s", l.wall_s},
          {"simulated", l.simulated_span > 0 ? json{{"span", l.simulated_span},
                                                    {"sequential_units", l.sequential_units}}
                                             : json()},
          {"jobs", jobs}};
}

JobLogFile::JobLogFile(const std::string& path) : path_(path), out_(path, std::ios::app) {
  if (!out_) throw Error(path + ": cannot open the job log for writing");
}

void JobLogFile::write(const SplitPhaseLog& l, size_t task) {
  out_ << job_log_json(l, task).dump() << '\n';
  out_.flush();
  if (!out_) throw Error(path_ + ": cannot write the job log (is the disk full?)");
}

namespace {

SplitPhaseLog log_of(const json& j) {
  SplitPhaseLog l;
  l.T = j.at("T").get<Time>();
  l.root = j.at("root").get<Addr>();
  l.P = j.at("P").get<double>();
  l.split = j.at("split").get<double>();
  l.executors = j.at("executors").get<size_t>();
  l.solved = j.at("solved").get<bool>();
  l.solved_job = j.at("solved_job").is_null() ? kNoJob : j.at("solved_job").get<size_t>();
  const json& c = j.at("coordinator");
  l.coordinator.try_calls = c.at("try_calls").get<uint64_t>();
  l.coordinator.time_units = c.at("units").get<Time>();
  l.coordinator.instructions = c.at("instructions").get<uint64_t>();
  l.coordinator.tests = c.at("tests").get<uint64_t>();
  l.coordinator_wall_s = c.at("wall_s").get<double>();
  l.wall_s = j.at("wall_s").get<double>();
  if (j.contains("simulated") && !j.at("simulated").is_null()) {
    l.simulated_span = j.at("simulated").at("span").get<Time>();
    l.sequential_units = j.at("simulated").at("sequential_units").get<Time>();
    if (l.simulated_span <= 0 || l.sequential_units < 0)
      throw Error("a simulated half's span must be positive and its units not negative");
  }
  for (const json& a : j.at("jobs")) {
    // (logs before parts of jobs had no eighth element)
    if (!a.is_array() || a.size() < 7 || a.size() > 8)
      throw Error("a job is not [units, ..., finished, part]");
    l.jobs.push_back({a[0].get<Time>(), a[1].get<uint64_t>(), a[2].get<uint64_t>(),
                      a[3].get<double>(), a[4].get<Time>(), a[5].get<double>(),
                      a[6].get<int>() != 0, a.size() == 8 && a[7].get<int>() != 0});
  }
  if (l.T <= 0 || l.coordinator.time_units < 0)
    throw Error("T must be positive and the coordinator's units not negative");
  if (l.solved_job != kNoJob && l.solved_job >= l.jobs.size())
    throw Error("solved_job " + std::to_string(l.solved_job) + " is not one of its " +
                std::to_string(l.jobs.size()) + " jobs");
  const size_t needed = l.solved_job == kNoJob ? l.jobs.size() : l.solved_job + 1;
  for (size_t i = 0; i < l.jobs.size(); ++i) {
    const JobCost& k = l.jobs[i];
    if (k.units < 0 || k.released_units < 0 || !(k.wall_s >= 0) || !(k.released_wall_s >= 0))
      throw Error("job " + std::to_string(i) + " has a negative cost or release");
    if (i > 0 && (k.released_units < l.jobs[i - 1].released_units ||
                  k.released_wall_s < l.jobs[i - 1].released_wall_s))
      throw Error("job " + std::to_string(i) + " is released before the job before it");
    if (i < needed && !k.finished)
      throw Error("job " + std::to_string(i) +
                  " did not finish, but the phase's outcome needs it (the log is of a stopped "
                  "phase)");
  }
  return l;
}

// The phase's halves in one measure: a replay each, their times added (they run one after the
// other). The replay knows only the coordinator's jobs: the parts that jobs gave away are added
// back to the job they came from (the one before them that is not a part).
ReplayPhase replay_phase(const SplitPhaseLog& l, bool wall) {
  ReplayPhase p;
  p.coordinator = wall ? l.coordinator_wall_s : static_cast<double>(l.coordinator.time_units);
  p.solved_job = kNoJob;
  for (size_t i = 0; i < l.jobs.size(); ++i) {
    const JobCost& j = l.jobs[i];
    const ReplayJob r =
        wall ? ReplayJob{j.wall_s, j.released_wall_s}
             : ReplayJob{static_cast<double>(j.units), static_cast<double>(j.released_units)};
    if (j.part && !p.jobs.empty())
      p.jobs.back().cost += r.cost;
    else
      p.jobs.push_back(r);
    if (i == l.solved_job) p.solved_job = p.jobs.size() - 1;
  }
  return p;
}

std::string share_text(double x) {
  char b[32];
  std::snprintf(b, sizeof b, x >= 0.001 ? "%.3f" : "%.1e", x);
  return b;
}

}  // namespace

std::vector<LoggedPhase> read_job_log(const std::string& path) {
  std::string text;
  if (!read_file_capped(path, kMaxRunFileBytes, &text))
    throw Error(path + ": cannot open the job log (" + std::strerror(errno) + ")");
  std::vector<LoggedPhase> out;
  std::istringstream in(text);
  std::string line;
  for (size_t n = 1; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    const std::string where = path + ":" + std::to_string(n) + ": ";
    const json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object())
      throw Error(where + "not a JSON object (a job log has one per line)");
    try {
      out.push_back({j.at("task").get<size_t>(), log_of(j)});
    } catch (const Error& e) {
      throw Error(where + e.what());
    } catch (const json::exception& e) {
      throw Error(where + "not a job log line (" + e.what() + ")");
    }
  }
  if (out.empty()) throw Error(path + ": the job log has no split phase");
  return out;
}

namespace {

// A log's phases with T >= 2^min_log2_T in the order they ran, each the halves of one (task, T);
// only_simulated: only the halves searched on simulated workers.
struct Phases {
  std::vector<std::pair<size_t, Time>> order;
  std::map<std::pair<size_t, Time>, std::vector<const SplitPhaseLog*>> halves;
};
Phases group_phases(const std::vector<LoggedPhase>& logged, int min_log2_T, bool only_simulated) {
  Phases ph;
  for (const LoggedPhase& p : logged) {
    if (p.log.T < (Time{1} << std::min(min_log2_T, 62))) continue;
    if (only_simulated && p.log.simulated_span <= 0) continue;
    const auto key = std::make_pair(p.task, p.log.T);
    if (!ph.halves.count(key)) ph.order.push_back(key);
    ph.halves[key].push_back(&p.log);
  }
  return ph;
}

// The halves searched on simulated workers (oops run --simulate-workers N): per phase, its units,
// how long it took on the N workers, and the speed-up, the real rule's with parts.
void print_simulated(const std::vector<LoggedPhase>& logged, const ScalingOptions& opt,
                     std::FILE* out) {
  Phases ph = group_phases(logged, opt.min_log2_T, true);
  auto& order = ph.order;
  auto& halves = ph.halves;
  if (order.empty()) return;
  std::fprintf(out, "# searched on simulated workers, in time units, with parts of jobs\n");
  std::fprintf(out, "%-5s %-7s %7s %9s %9s %12s %12s %9s %10s\n", "task", "T", "workers", "jobs",
               "parts", "units", "span", "speed-up", "efficiency");
  double all_units = 0, all_span = 0;
  size_t workers = 0;
  for (const auto& key : order) {
    double units = 0, span = 0;
    size_t jobs = 0, parts = 0;
    for (const SplitPhaseLog* l : halves[key]) {
      units += static_cast<double>(l->sequential_units);
      span += static_cast<double>(l->simulated_span);
      workers = std::max(workers, l->executors);
      for (const JobCost& j : l->jobs) (j.part ? parts : jobs) += 1;
    }
    const double speedup = span > 0 ? units / span : 0;
    std::fprintf(out, "%-5zu %-7s %7zu %9zu %9zu %12.4g %12.4g %9.1f %10.2f\n", key.first,
                 phase_text(key.second).c_str(), halves[key][0]->executors, jobs, parts, units,
                 span, speedup, speedup / static_cast<double>(halves[key][0]->executors));
    all_units += units;
    all_span += span;
  }
  const double speedup = all_span > 0 ? all_units / all_span : 0;
  std::fprintf(out, "%-5s %-7s %7zu %9s %9s %12.4g %12.4g %9.1f %10.2f\n", "all", "", workers, "",
               "", all_units, all_span, speedup, speedup / static_cast<double>(workers));
  std::fprintf(out,
               "# units: the half phases' work as the sequential search counts it; span: their "
               "length on the workers, replays of paths included; the replay below adds the "
               "parts back to their jobs\n");
}

}  // namespace

int cmd_scaling(const std::string& path, const ScalingOptions& opt, std::FILE* out) {
  const std::vector<LoggedPhase> logged = read_job_log(path);
  print_simulated(logged, opt, out);
  // the units the log's executors did in a second, to put the latency in units
  double units = 0, wall = 0;
  for (const LoggedPhase& p : logged)
    for (const JobCost& j : p.log.jobs)
      if (j.finished) units += static_cast<double>(j.units), wall += j.wall_s;
  const double units_per_s = wall > 0 ? units / wall : 0;
  const double latency = opt.wall ? opt.latency_s : opt.latency_s * units_per_s;

  Phases ph = group_phases(logged, opt.min_log2_T, false);
  auto& order = ph.order;
  auto& halves = ph.halves;
  if (order.empty())
    throw Error(path + ": no split phase with T >= 2^" + std::to_string(opt.min_log2_T));

  std::fprintf(out, "# %s: replayed in %s, %d thread%s a rank, a message %.0f us (%s)\n",
               path.c_str(), opt.wall ? "wall seconds" : "time units", opt.threads,
               opt.threads == 1 ? "" : "s", opt.latency_s * 1e6,
               opt.wall ? "wall" : (share_text(latency) + " units").c_str());
  std::fprintf(out, "%-5s %-7s %6s %9s %9s %9s", "task", "T", "halves", "jobs", "max job", "coord");
  for (int n : opt.ranks) std::fprintf(out, " %11s", ("N=" + std::to_string(n)).c_str());
  std::fprintf(out, "\n");
  std::vector<double> all_makespan(opt.ranks.size(), 0.0);
  double all_sequential = 0;
  size_t all_jobs = 0, rows = 0;
  auto cells = [&](const std::vector<double>& makespan, const std::vector<double>* balance,
                   double sequential) {
    for (size_t k = 0; k < opt.ranks.size(); ++k) {
      const double speedup = makespan[k] > 0 ? sequential / makespan[k] : 0;
      char cell[32];
      if (balance)
        std::snprintf(cell, sizeof cell, "%.1f/%.2f", speedup,
                      sequential > 0 ? (*balance)[k] / sequential : 1);
      else
        std::snprintf(cell, sizeof cell, "%.1f", speedup);
      std::fprintf(out, " %11s", cell);
    }
    std::fprintf(out, "\n");
  };
  for (const auto& key : order) {
    std::vector<double> makespan(opt.ranks.size(), 0.0), balance(opt.ranks.size(), 0.0);
    double sequential = 0, largest = 0, coordinator = 0;
    size_t jobs = 0;
    for (const SplitPhaseLog* l : halves[key]) {
      const ReplayPhase p = replay_phase(*l, opt.wall);
      for (size_t k = 0; k < opt.ranks.size(); ++k) {
        const ReplayOutcome o = replay(p, {opt.ranks[k], opt.threads, latency});
        makespan[k] += o.makespan;
        balance[k] += o.balance * o.sequential;  // weighted by the half's work
        if (k == 0) {                            // the same for every N
          sequential += o.sequential;
          jobs += o.jobs;
          largest = std::max(largest, o.largest_job);
          coordinator += o.coordinator;
        }
      }
    }
    if (jobs == 0) continue;  // a half whose program ran alone (no job): nothing to split
    ++rows;
    std::fprintf(out, "%-5zu %-7s %6zu %9zu %9s %9s", key.first, phase_text(key.second).c_str(),
                 halves[key].size(), jobs,
                 share_text(sequential > 0 ? largest / sequential : 0).c_str(),
                 share_text(sequential > 0 ? coordinator / sequential : 0).c_str());
    cells(makespan, &balance, sequential);
    all_sequential += sequential;
    all_jobs += jobs;
    for (size_t k = 0; k < opt.ranks.size(); ++k) all_makespan[k] += makespan[k];
  }
  if (rows == 0) throw Error(path + ": no phase handed out a job");
  std::fprintf(out, "%-5s %-7s %6s %9zu %9s %9s", "all", "", "", all_jobs, "", "");
  cells(all_makespan, nullptr, all_sequential);
  std::fprintf(out,
               "# each cell: speed-up over one worker / load balance (mean busy / busiest); max "
               "job and coord: the largest job's and the coordinator's share of the work; all: "
               "the phases one after another\n");
  return 0;
}

}  // namespace oops
