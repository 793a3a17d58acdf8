#include "run/checkpoint.hpp"

#include "core/files.hpp"
#include "core/hash.hpp"
#include "run/atomic_file.hpp"

namespace oops {

namespace {

constexpr int kCheckpointVersion = 1;

}  // namespace

void to_json(nlohmann::json& j, const SearchState& st) {
  nlohmann::json discovered = nlohmann::json::array(), tasks = nlohmann::json::array();
  for (const Program& p : st.discovered) discovered.push_back({p.start, p.end});
  for (const Task& t : st.tasks) tasks.push_back({t.family, t.instance});
  j = {{"code", st.code},
       {"a_frozen", st.a_frozen},
       {"a_last", st.a_last},
       {"discovered", discovered},
       {"tasks", tasks},
       {"next", st.next},
       {"stats", st.stats},
       {"in_task", st.in_task},
       {"next_phase", st.next_phase},
       {"task_stats", st.task_stats},
       {"task_work", st.task_work},
       {"task_wall_s", st.task_wall_s}};
}

void from_json(const nlohmann::json& j, SearchState& st) {
  st = SearchState{};
  st.code = j.at("code").get<std::vector<Token>>();
  st.a_frozen = j.at("a_frozen").get<Addr>();
  st.a_last = j.at("a_last").get<Addr>();
  for (const auto& p : j.at("discovered"))
    st.discovered.push_back({p.at(0).get<Addr>(), p.at(1).get<Addr>()});
  for (const auto& t : j.at("tasks"))
    st.tasks.push_back({t.at(0).get<size_t>(), t.at(1).get<int64_t>()});
  st.next = j.at("next").get<size_t>();
  st.stats = j.at("stats").get<SearchStats>();
  st.in_task = j.at("in_task").get<bool>();
  st.next_phase = j.at("next_phase").get<int>();
  st.task_stats = j.at("task_stats").get<SearchStats>();
  // a checkpoint written before `work` was reported: the work is what was counted
  st.task_work =
      j.contains("task_work") ? j["task_work"].get<Work>() : Work::counted(st.task_stats);
  st.task_wall_s = j.at("task_wall_s").get<double>();
}

std::string checkpoint_path(const std::string& dir) { return dir + "/checkpoint.json"; }

void write_checkpoint(const std::string& dir, const Experiment& x, const Searcher& s,
                      const nlohmann::json& tasks, size_t max_tasks) {
  nlohmann::json body = {{"format", "oops-checkpoint"},
                         {"version", kCheckpointVersion},
                         {"experiment", x.name},
                         {"experiment_hash", hex64(fnv1a(x.text))},
                         {"max_tasks", max_tasks},
                         {"search", s.state()},
                         {"results", tasks}};
  body["checksum"] = hex64(fnv1a(body.dump()));
  write_file_atomic(checkpoint_path(dir), body.dump() + "\n");
}

nlohmann::json read_checkpoint(const std::string& dir, const Experiment& x) {
  const std::string path = checkpoint_path(dir);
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

}  // namespace oops
