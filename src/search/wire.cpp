#include "search/wire.hpp"

#include <cstring>

namespace oops {

namespace {

using nlohmann::json;

json stats_json(const SearchStats& s) {
  json j = json::array();
  SearchStats::fields([&](const char*, const auto& v) { j.push_back(v); }, s);
  return j;
}

SearchStats stats_of(const json& j) {
  SearchStats s;
  size_t k = 0;
  SearchStats::fields([&](const char*, auto& v) { v = j.at(k++).get<std::decay_t<decltype(v)>>(); },
                      s);
  return s;
}

json programs_json(const std::vector<Program>& ps) {
  json j = json::array();
  for (const Program& p : ps) j.push_back({p.start, p.end});
  return j;
}

std::vector<Program> programs_of(const json& j) {
  std::vector<Program> ps;
  for (const json& p : j) ps.push_back({p.at(0).get<Addr>(), p.at(1).get<Addr>()});
  return ps;
}

std::vector<uint8_t> bytes_of(const json& j) { return json::to_cbor(j); }

// The bytes as JSON; `what` names the message in the error.
json json_of(const std::vector<uint8_t>& bytes, const char* what) {
  json j = json::from_cbor(bytes, true, false);
  if (j.is_discarded() || !j.is_object()) throw Error(std::string("cluster: a garbled ") + what);
  return j;
}

template <class F>
auto decoding(const char* what, F&& f) {
  try {
    return f();
  } catch (const json::exception& e) {
    throw Error(std::string("cluster: a garbled ") + what + " (" + e.what() + ")");
  }
}

}  // namespace

std::vector<uint8_t> encode(const PhaseSetup& s) {
  json tasks = json::array();
  for (const Task& t : s.tasks) tasks.push_back({t.family, t.instance, t.tape});
  return bytes_of({{"code", s.frozen.code},
                   {"a_last", s.frozen.a_last},
                   {"discovered", programs_json(s.frozen.discovered)},
                   {"running_start", s.running_start},
                   {"tasks", tasks},
                   {"T", s.T},
                   {"root", s.root},
                   {"ring", s.ring},
                   {"first", s.first},
                   {"P", s.P},
                   {"continue_root", s.continue_root}});
}

std::vector<uint8_t> encode(const Job& j) {
  return bytes_of({{"path", j.path},
                   {"batch", j.batch},
                   {"after", j.after},
                   {"end", j.end},
                   {"before", stats_json(j.before)}});
}

std::vector<uint8_t> encode(const JobResult& r) {
  return bytes_of({{"finished", r.finished},
                   {"solved", r.solved},
                   {"stats", stats_json(r.stats)},
                   {"solution", r.solution},
                   {"results", r.results},
                   {"wall_s", r.wall_s}});
}

PhaseSetup decode_setup(const std::vector<uint8_t>& bytes) {
  return decoding("phase setup", [&] {
    const json j = json_of(bytes, "phase setup");
    PhaseSetup s;
    s.frozen.code = j.at("code").get<std::vector<Token>>();
    s.frozen.a_last = j.at("a_last").get<Addr>();
    s.frozen.discovered = programs_of(j.at("discovered"));
    s.running_start = j.at("running_start").get<Addr>();
    for (const json& t : j.at("tasks"))
      s.tasks.push_back({t.at(0).get<size_t>(), t.at(1).get<int64_t>(), t.at(2).get<int64_t>()});
    s.T = j.at("T").get<Time>();
    s.root = j.at("root").get<Addr>();
    s.ring = j.at("ring").get<std::vector<size_t>>();
    s.first = j.at("first").get<size_t>();
    s.P = j.at("P").get<double>();
    s.continue_root = j.at("continue_root").get<bool>();
    return s;
  });
}

Job decode_job(const std::vector<uint8_t>& bytes) {
  return decoding("job", [&] {
    const json j = json_of(bytes, "job");
    return Job{j.at("path").get<std::vector<Token>>(), j.at("batch").get<std::vector<Token>>(),
               j.at("after").get<Token>(), j.at("end").get<uint64_t>(), stats_of(j.at("before"))};
  });
}

JobResult decode_result(const std::vector<uint8_t>& bytes) {
  return decoding("job result", [&] {
    const json j = json_of(bytes, "job result");
    JobResult r;
    r.finished = j.at("finished").get<bool>();
    r.solved = j.at("solved").get<bool>();
    r.stats = stats_of(j.at("stats"));
    r.solution = j.at("solution").get<std::vector<Token>>();
    r.results = j.at("results").get<std::vector<json>>();
    r.wall_s = j.at("wall_s").get<double>();
    return r;
  });
}

std::vector<uint8_t> encode_keyed(uint64_t key, const std::vector<uint8_t>& body) {
  std::vector<uint8_t> m(sizeof key + body.size());
  std::memcpy(m.data(), &key, sizeof key);  // the ranks of one run share a byte order
  std::memcpy(m.data() + sizeof key, body.data(), body.size());
  return m;
}

uint64_t decode_key(const std::vector<uint8_t>& bytes, std::vector<uint8_t>& body) {
  uint64_t key = 0;
  if (bytes.size() < sizeof key) throw Error("cluster: a message too short for its key");
  std::memcpy(&key, bytes.data(), sizeof key);
  body.assign(bytes.begin() + sizeof key, bytes.end());
  return key;
}

}  // namespace oops
