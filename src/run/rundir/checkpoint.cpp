#include "run/rundir/checkpoint.hpp"

#include "core/files.hpp"
#include "core/hash.hpp"
#include "run/rundir/atomic_file.hpp"
#include "run/rundir/json_text.hpp"
#include "run/rundir/summary.hpp"

namespace oops {

namespace {

constexpr int kCheckpointVersion = 1;

}  // namespace

void to_json(nlohmann::json& j, const SearchState& st) {
  nlohmann::json discovered = nlohmann::json::array(), tasks = nlohmann::json::array();
  const FrozenCode& f = st.frozen;
  for (const Program& p : f.discovered) discovered.push_back({p.start, p.end});
  // [family, instance, tape] (a checkpoint before tasks of several tapes: [family, instance])
  for (const Task& t : st.tasks) tasks.push_back({t.family, t.instance, t.tape});
  j = {{"code", f.code},
       {"a_frozen", f.a_frozen()},
       {"a_last", f.a_last},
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
  FrozenCode& f = st.frozen;
  for (const auto& z : json_array(j.at("code"), "code"))
    f.code.push_back(exact_integer<Token>(z, "code"));
  // a_frozen is written for people reading the file: the code says it
  if (exact_integer<Addr>(j.at("a_frozen"), "a_frozen") != f.a_frozen())
    throw Error("checkpoint: the frozen code does not match a_frozen");
  f.a_last = exact_integer<Addr>(j.at("a_last"), "a_last");
  for (const auto& p : json_array(j.at("discovered"), "discovered"))
    f.discovered.push_back(
        {exact_integer<Addr>(p.at(0), "discovered"), exact_integer<Addr>(p.at(1), "discovered")});
  for (const auto& t : json_array(j.at("tasks"), "tasks")) {
    const int64_t n = exact_integer<int64_t>(t.at(1), "tasks");
    st.tasks.push_back({exact_integer<size_t>(t.at(0), "tasks"), n,
                        t.size() > 2 ? exact_integer<int64_t>(t.at(2), "tasks") : n});
  }
  st.next = exact_integer<size_t>(j.at("next"), "next");
  st.stats = j.at("stats").get<SearchStats>();
  st.in_task = j.at("in_task").get<bool>();
  st.next_phase = exact_integer<int>(j.at("next_phase"), "next_phase");
  st.task_stats = j.at("task_stats").get<SearchStats>();
  // a checkpoint written before `work` was reported: the work is what was counted
  st.task_work =
      j.contains("task_work") ? j["task_work"].get<Work>() : Work::counted(st.task_stats);
  st.task_wall_s = j.at("task_wall_s").get<double>();
}

std::string checkpoint_path(const std::string& dir) { return dir + "/checkpoint.json"; }

nlohmann::json checkpoint_json(const Experiment& x, const Searcher& s, const nlohmann::json& tasks,
                               size_t max_tasks) {
  nlohmann::json body = {{"format", "oops-checkpoint"},
                         {"version", kCheckpointVersion},
                         {"experiment", x.name},
                         {"experiment_hash", hex64(fnv1a(x.text))},
                         {"max_tasks", max_tasks},
                         {"search", s.state()},
                         {"results", tasks}};
  body["checksum"] = hex64(fnv1a(body.dump()));
  return body;
}

void write_checkpoint(const std::string& dir, const Experiment& x, const Searcher& s,
                      const nlohmann::json& tasks, size_t max_tasks) {
  write_file_atomic(checkpoint_path(dir), checkpoint_json(x, s, tasks, max_tasks).dump() + "\n");
}

nlohmann::json read_checkpoint(const std::string& dir, const Experiment& x) {
  const std::string path = checkpoint_path(dir);
  std::string text;
  if (!read_file_capped(path, kMaxRunFileBytes, &text, Links::REFUSE))
    throw Error(path + ": cannot read (no checkpoint: was this run started by oops run?)");
  return parse_checkpoint(text, path, x);
}

nlohmann::json parse_checkpoint(const std::string& text, const std::string& path,
                                const Experiment& x) {
  if (nested_too_deep(text))
    throw Error(path + ": corrupted (nested deeper than " + std::to_string(kMaxJsonDepth) + ")");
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
  if (holds_control_character(j))
    throw Error(path + ": edited (a text holds a control character, which oops never writes)");
  // the header's fields read by their type: value() throws a JSON error on another type (a
  // "format" of 34), get<int>() casts a float or a wider integer (a version 4294967297 became 1)
  auto str = [&](const char* key) {
    return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
  };
  if (str("format") != "oops-checkpoint") throw Error(path + ": not an oops checkpoint");
  const nlohmann::json version = j.contains("version") ? j["version"] : nlohmann::json(0);
  if (!version.is_number_integer() || version != kCheckpointVersion)
    throw Error(path + ": checkpoint format version " + version.dump() +
                ", this oops reads version " + std::to_string(kCheckpointVersion));
  const std::string name = str("experiment");
  if (name != x.name || str("experiment_hash") != hex64(fnv1a(x.text)))
    throw Error(path + ": checkpoint of another experiment (" + (name.empty() ? "?" : name) +
                ") or of a changed experiment file");
  if (j.contains("max_tasks")) {
    try {
      exact_integer<size_t>(j["max_tasks"], "max_tasks");
    } catch (const Error& e) {
      throw Error(path + ": " + e.what());
    }
  }
  return j;
}

void restore_checkpoint(Searcher& s, nlohmann::json& tasks, const nlohmann::json& cp,
                        const std::string& path) {
  try {
    s.restore(cp.at("search").get<SearchState>());
    tasks = cp.at("results");
    if (!tasks.is_array() || tasks.size() > s.tasks_done() + 1)
      throw Error("results do not match the search state");
    make_summary(s, tasks);  // every field a summary reads, of its type
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": incomplete (" + e.what() + ")");
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
}

}  // namespace oops
