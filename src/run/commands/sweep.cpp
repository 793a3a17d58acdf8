#include "run/commands/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>
#include <sstream>

#include "domains/registry.hpp"
#include "experiment/toml.hpp"
#include "run/analysis/scorecard.hpp"
#include "run/rundir/summary.hpp"
#include "run/rundir/text.hpp"
#include "search/search.hpp"

namespace oops {

namespace {

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::string unquote(const std::string& s) {
  if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front())
    return s.substr(1, s.size() - 2);
  return s;
}

// An axis value as a TOML node (held as the key "v" of a table that owns it): a TOML value as
// written, else a list of bare words ([c2, defnp]) as an array of strings, else the text itself
// as a string.
toml::table value_node(const std::string& text) {
  const std::string t = trim(text);
  try {
    return toml::parse("v = " + t);
  } catch (const toml::parse_error&) {
  } catch (const TomlInternalCheck&) {
  }
  toml::table holder;
  if (t.size() >= 2 && t.front() == '[' && t.back() == ']') {
    toml::array a;
    const std::string inner = trim(t.substr(1, t.size() - 2));
    if (!inner.empty())
      for (const std::string& w : split(inner, ',')) a.push_back(unquote(trim(w)));
    holder.insert("v", std::move(a));
  } else {
    holder.insert("v", unquote(t));
  }
  return holder;
}

// "A before B, C after D": moves in the instruction list, one after the other.
void reorder(toml::array& list, const std::string& spec, const std::string& key) {
  const std::string s = trim(spec);
  if (s.empty() || s == "as is") return;
  auto index_of = [&](const std::string& name) {
    for (size_t i = 0; i < list.size(); ++i)
      if (auto v = list[i].value<std::string>(); v && *v == name) return i;
    throw Error(key + ": '" + name + "' is not in the instruction list");
  };
  for (const std::string& move : split(s, ',')) {
    std::istringstream words(trim(move));
    std::string a, where, b, extra;
    words >> a >> where >> b;
    if (a.empty() || b.empty() || (where != "before" && where != "after") || (words >> extra))
      throw Error(key + ": '" + trim(move) + "' is not 'NAME before NAME' or 'NAME after NAME'");
    list.erase(list.begin() + static_cast<std::ptrdiff_t>(index_of(a)));
    const size_t to = index_of(b) + (where == "after" ? 1 : 0);
    list.insert(list.begin() + static_cast<std::ptrdiff_t>(to), a);
  }
}

struct VariantResult {
  std::vector<std::string> values;
  std::vector<TaskResult> tasks;
  std::vector<std::string> frozen;  // q^1, q^2, ... as text
  double wall_s = 0;
  bool gave_up = false;
  std::vector<FactScore> scores;  // the experiment's [[paper]] facts judged on these tasks
};

// One letter per published fact (R reproduced, p partly, n not reproduced, - not reached) and the
// number reproduced, e.g. "R R p p - - - - (2/8)".
std::string scorecard_cell(const std::vector<FactScore>& scores) {
  if (scores.empty()) return "";
  std::string c;
  size_t reproduced = 0;
  for (const FactScore& f : scores) {
    const char* letter = f.verdict == Verdict::REPRODUCED       ? "R"
                         : f.verdict == Verdict::PARTLY         ? "p"
                         : f.verdict == Verdict::NOT_REPRODUCED ? "n"
                                                                : "-";
    c += (c.empty() ? "" : " ") + std::string(letter);
    reproduced += f.verdict == Verdict::REPRODUCED;
  }
  return c + " (" + std::to_string(reproduced) + "/" + std::to_string(scores.size()) + ")";
}

std::string cell(const Language& lang, const TaskResult& r) {
  if (!r.solved) return "given up after " + phase_text(r.T);
  std::string c = (r.search == "fresh" ? "F " : "P ") + phase_text(r.T);
  if (r.search == "fresh")
    c += " " + lang.format(r.program);
  else if (!r.new_tokens.empty())
    c += " +" + lang.format(r.new_tokens);
  return c;
}

}  // namespace

SweepAxis parse_axis(const std::string& arg) {
  const size_t eq = arg.find('=');
  if (eq == std::string::npos || trim(arg.substr(0, eq)).empty())
    throw Error("--axis '" + arg + "': expected KEY=VALUE1;VALUE2;...");
  SweepAxis a;
  a.key = trim(arg.substr(0, eq));
  for (const std::string& v : split(arg.substr(eq + 1), ';')) a.values.push_back(trim(v));
  return a;
}

std::string set_experiment_key(const std::string& text, const std::string& source,
                               const std::string& key, const std::string& value) {
  toml::table root = parse_toml(text, source);
  const std::vector<std::string> path = split(key, '.');
  toml::node* at = &root;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    if (toml::table* t = at->as_table()) {
      if (!t->get(path[i])) t->insert(path[i], toml::table{});
      at = t->get(path[i]);
    } else if (toml::array* a = at->as_array()) {
      size_t k = 0;
      const bool number =
          !path[i].empty() && std::all_of(path[i].begin(), path[i].end(), ::isdigit);
      if (number) k = std::stoul(path[i]);
      if (!number || k < 1 || k > a->size())
        throw Error("--axis " + key + ": '" + path[i] + "' is not an entry 1.." +
                    std::to_string(a->size()) + " of '" + path[i - 1] + "'");
      at = a->get(k - 1);
    } else {
      throw Error("--axis " + key + ": '" + path[i - 1] + "' is not a table");
    }
  }
  toml::table* parent = at->as_table();
  if (!parent)
    throw Error("--axis " + key + ": '" + (path.size() > 1 ? path[path.size() - 2] : key) +
                "' is not a table");
  const std::string& last = path.back();
  const toml::table holder = value_node(value);
  const toml::node& v = *holder.get("v");
  if (key == "language.instructions" && v.is_string()) {
    toml::array* list = parent->get_as<toml::array>(last);
    if (!list) throw Error("--axis " + key + ": the experiment has no instruction list");
    reorder(*list, *v.value<std::string>(), key);
  } else {
    v.visit([&](const auto& node) { parent->insert_or_assign(last, node); });
  }
  std::stringstream out;
  out << toml::toml_formatter{root} << "\n";
  return out.str();
}

void run_sweep(const SweepOptions& opt, std::FILE* out) {
  const Experiment base = load_experiment(opt.experiment);
  // every combination of values, the first axis varying slowest
  std::vector<std::vector<size_t>> grid(1);
  for (const SweepAxis& a : opt.axes) {
    if (a.values.empty()) throw Error("--axis " + a.key + ": no values");
    std::vector<std::vector<size_t>> next;
    for (const auto& g : grid)
      for (size_t v = 0; v < a.values.size(); ++v) {
        next.push_back(g);
        next.back().push_back(v);
      }
    grid = std::move(next);
  }
  // build every variant first, so that a bad value fails before hours of searching
  std::vector<Experiment> variants;
  for (const auto& g : grid) {
    std::string text = base.text;
    for (size_t i = 0; i < opt.axes.size(); ++i)
      text = set_experiment_key(text, base.path, opt.axes[i].key, opt.axes[i].values[g[i]]);
    std::string label;
    for (size_t i = 0; i < opt.axes.size(); ++i)
      label += (i ? ", " : "") + opt.axes[i].key + " = " + opt.axes[i].values[g[i]];
    try {
      variants.push_back(
          parse_experiment(text, base.path + (label.empty() ? "" : " [" + label + "]"), base.dir));
    } catch (const Error& e) {
      throw Error(std::string("sweep variant: ") + e.what());
    }
    if (opt.max_phase > 0) {  // a cap for every task, a family's own max_phase too
      variants.back().search.max_phase = opt.max_phase;
      for (TaskFamily& f : variants.back().families) f.max_phase = 0;
    }
  }

  std::vector<VariantResult> results;
  size_t columns = 0;
  for (size_t v = 0; v < variants.size(); ++v) {
    const Experiment& x = variants[v];
    VariantResult r;
    for (size_t i = 0; i < opt.axes.size(); ++i) r.values.push_back(opt.axes[i].values[grid[v][i]]);
    std::fprintf(stderr, "sweep: variant %zu/%zu %s\n", v + 1, variants.size(), x.path.c_str());
    Searcher s(x);
    s.set_parallelism({.threads = opt.threads});
    const auto t0 = std::chrono::steady_clock::now();
    while (!s.finished() && (opt.tasks == 0 || r.tasks.size() < opt.tasks)) {
      r.tasks.push_back(s.solve_next());
      if (!r.tasks.back().solved) r.gave_up = true;
    }
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const Model& m = s.model();
    nlohmann::json entries = nlohmann::json::array();
    for (const TaskResult& t : r.tasks) entries.push_back(task_json(m.lang, t));
    r.scores = score_run(x.paper, make_summary(s, entries));
    for (const Program& p : m.discovered)
      r.frozen.push_back(
          m.lang.format(std::vector<Token>(m.code.begin() + p.start, m.code.begin() + p.end + 1)));
    columns = std::max(columns, r.tasks.size());
    if (opt.json) {
      nlohmann::json j = {{"variant", nlohmann::json::object()},
                          {"tasks", nlohmann::json::array()},
                          {"frozen", r.frozen},
                          {"wall_s", r.wall_s},
                          {"paper", nlohmann::json::array()}};
      for (const FactScore& f : r.scores)
        j["paper"].push_back({{"fact", f.fact.fact}, {"verdict", verdict_text(f.verdict)}});
      for (size_t i = 0; i < opt.axes.size(); ++i) j["variant"][opt.axes[i].key] = r.values[i];
      for (const TaskResult& t : r.tasks)
        j["tasks"].push_back({{"index", t.index},
                              {"solved", t.solved},
                              {"search", t.search},
                              {"T", t.T},
                              {"program", m.lang.format(t.program)},
                              {"new_tokens", m.lang.format(t.new_tokens)},
                              {"tests", t.stats.tests},
                              {"time_units", t.stats.time_units}});
      std::fprintf(out, "%s\n", j.dump().c_str());
      std::fflush(out);
    } else {
      results.push_back(std::move(r));
    }
  }
  if (opt.json) return;

  // one markdown table: the axes' values, then each task (F fresh, P prolongation, its phase T,
  // and the program or the tokens it added), then the frozen programs, the time units spent and the
  // published facts' verdicts
  std::string head = "|", rule = "|";
  for (const SweepAxis& a : opt.axes) {
    head += " " + a.key + " |";
    rule += "---|";
  }
  for (size_t k = 1; k <= columns; ++k) {
    head += " task " + std::to_string(k) + " |";
    rule += "---|";
  }
  head += " frozen | time units | paper | wall s |";
  rule += "---|---|---|---|";
  std::fprintf(out, "%s\n%s\n", head.c_str(), rule.c_str());
  for (size_t v = 0; v < results.size(); ++v) {
    const VariantResult& r = results[v];
    const Language vl = variants[v].language();
    std::string row = "|";
    for (const std::string& val : r.values) row += " " + val + " |";
    for (size_t k = 0; k < columns; ++k)
      row += " " + (k < r.tasks.size() ? cell(vl, r.tasks[k]) : std::string()) + " |";
    std::string frozen;
    for (size_t k = 0; k < r.frozen.size(); ++k)
      frozen += (k ? "; " : "") + std::string("q^") + std::to_string(k + 1) + " " + r.frozen[k];
    Time units = 0;
    for (const TaskResult& t : r.tasks) units += t.stats.time_units;
    char wall[32];
    std::snprintf(wall, sizeof wall, "%.1f", r.wall_s);
    row += " " + frozen + " | " + std::to_string(units) + " | " + scorecard_cell(r.scores) + " | " +
           wall + " |";
    std::fprintf(out, "%s\n", row.c_str());
  }
}

}  // namespace oops
