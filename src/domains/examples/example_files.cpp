// Reading examples: inline (JSON converted from the experiment's TOML), JSONL, CSV, OEIS b-files,
// and OEIS's stripped and names files. Every
// malformed entry is one Error naming where it is; nothing is guessed.
#include <algorithm>
#include <charconv>
#include <limits>

#include "core/safe_text.hpp"
#include "domains/examples/examples.hpp"

namespace oops {

namespace {

// A line's values are few; deeper nesting is a mistake, refused before it is built.
constexpr int kMaxJsonDepth = 3;

// a short, printable excerpt for a message: nothing more of a data file is ever quoted
std::string shown(const std::string& s) { return printable_excerpt(s); }

std::string shown(const nlohmann::json& v) {
  return shown(v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

Value integer_value(const nlohmann::json& v, const std::string& what) {
  if (v.is_number_unsigned() && v.get<uint64_t>() > uint64_t{std::numeric_limits<Value>::max()})
    throw Error(what + " " + shown(v) + " is out of range");
  if (!v.is_number_integer()) throw Error(what + " must be integers (got " + shown(v) + ")");
  return v.get<Value>();
}

// `in` or `out` of an example: an integer or an array of integers
std::vector<Value> values(const nlohmann::json& v, const std::string& key) {
  std::vector<Value> out;
  const std::string what = "'" + key + "'";
  if (!v.is_array()) {
    out.push_back(integer_value(v, what));
    return out;
  }
  for (const nlohmann::json& e : v) out.push_back(integer_value(e, what));
  return out;
}

Example example_from_json(const nlohmann::json& e) {
  if (!e.is_object())
    throw Error("an example must be a table {in = ..., out = ...} (got " + shown(e) + ")");
  Example ex;
  bool has_out = false;
  for (const auto& [key, v] : e.items()) {
    if (key == "in") {
      ex.in = values(v, key);
    } else if (key == "out") {
      ex.out = values(v, key);
      has_out = true;
    } else {
      throw Error("unknown key '" + key + "' in an example (in, out)");
    }
  }
  if (!has_out || ex.out.empty()) throw Error("an example needs 'out', at least one value");
  return ex;
}

// The lines of `text` without their ends ("\n" or "\r\n").
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  size_t a = 0;
  while (a < text.size()) {
    size_t b = text.find('\n', a);
    if (b == std::string::npos) b = text.size();
    std::string line = text.substr(a, b - a);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    a = b + 1;
  }
  return lines;
}

std::string trimmed(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

std::vector<std::string> fields_of(const std::string& line) {
  std::vector<std::string> fields;
  size_t a = 0;
  for (;;) {
    const size_t b = line.find(',', a);
    fields.push_back(trimmed(line.substr(a, b == std::string::npos ? b : b - a)));
    if (b == std::string::npos) return fields;
    a = b + 1;
  }
}

void check_count(const std::vector<Example>& examples, const std::string& where) {
  if (examples.empty()) throw Error(where + "no examples");
}

}  // namespace

std::vector<Example> examples_from_json(const nlohmann::json& list) {
  if (!list.is_array()) throw Error("'examples' must be an array of tables {in = ..., out = ...}");
  std::vector<Example> out;
  for (const nlohmann::json& e : list) {
    try {
      out.push_back(example_from_json(e));
    } catch (const Error& err) {
      throw Error("example " + std::to_string(out.size() + 1) + ": " + err.what());
    }
  }
  check_count(out, "'examples': ");
  return out;
}

std::vector<Example> examples_from_jsonl(const std::string& text, const std::string& file) {
  std::vector<Example> out;
  const std::vector<std::string> lines = lines_of(text);
  for (size_t k = 0; k < lines.size(); ++k) {
    const std::string at = file + ":" + std::to_string(k + 1) + ": ";
    if (trimmed(lines[k]).empty()) continue;
    nlohmann::json e;
    try {
      e = nlohmann::json::parse(lines[k],
                                [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
                                  if (depth > kMaxJsonDepth)
                                    throw Error(at + "nested too deeply for an example");
                                  return true;
                                });
    } catch (const nlohmann::json::parse_error& err) {
      throw Error(at + "invalid JSON at column " + std::to_string(err.byte));
    }
    try {
      out.push_back(example_from_json(e));
    } catch (const Error& err) {
      throw Error(at + err.what());
    }
  }
  check_count(out, file + ": ");
  return out;
}

std::vector<Example> examples_from_csv(const std::string& text, const std::string& file) {
  const std::vector<std::string> lines = lines_of(text);
  if (lines.empty() || trimmed(lines[0]).empty())
    throw Error(file + ":1: the first line must be the header, naming each column in or out");
  const std::vector<std::string> header = fields_of(lines[0]);
  size_t outputs = 0;
  for (size_t c = 0; c < header.size(); ++c) {
    if (header[c] != "in" && header[c] != "out")
      throw Error(file + ":1: column " + std::to_string(c + 1) + " is named '" + shown(header[c]) +
                  "'; the header names each column in or out");
    outputs += header[c] == "out";
  }
  if (outputs == 0) throw Error(file + ":1: the header names no out column");
  std::vector<Example> out;
  for (size_t k = 1; k < lines.size(); ++k) {
    const std::string at = file + ":" + std::to_string(k + 1) + ": ";
    if (trimmed(lines[k]).empty()) continue;
    const std::vector<std::string> fields = fields_of(lines[k]);
    if (fields.size() != header.size())
      throw Error(at + std::to_string(fields.size()) + " fields, the header has " +
                  std::to_string(header.size()));
    Example ex;
    for (size_t c = 0; c < fields.size(); ++c) {
      const std::string& f = fields[c];
      Value v = 0;
      const char* end = f.data() + f.size();
      const auto [ptr, ec] = std::from_chars(f.data(), end, v);
      if (f.empty() || ec == std::errc::result_out_of_range || ec != std::errc() || ptr != end)
        throw Error(at + "field " + std::to_string(c + 1) + " ('" + shown(f) + "') is " +
                    (ec == std::errc::result_out_of_range ? "out of range" : "not an integer"));
      (header[c] == "in" ? ex.in : ex.out).push_back(v);
    }
    out.push_back(std::move(ex));
  }
  check_count(out, file + ": ");
  return out;
}

std::vector<Example> examples_from_bfile(const std::string& text, const std::string& file) {
  std::vector<Example> out;
  const std::vector<std::string> lines = lines_of(text);
  for (size_t k = 0; k < lines.size(); ++k) {
    const std::string at = file + ":" + std::to_string(k + 1) + ": ";
    const std::string line = trimmed(lines[k]);
    if (line.empty() || line[0] == '#') continue;
    // two integers separated by spaces or tabs
    const size_t gap = line.find_first_of(" \t");
    const std::string n_text = line.substr(0, gap);
    const std::string v_text = gap == std::string::npos ? "" : trimmed(line.substr(gap));
    Value n = 0, v = 0;
    const auto parse = [](const std::string& f, Value* x) {
      const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), *x);
      return ec == std::errc() && ptr == f.data() + f.size() && !f.empty()
                 ? std::errc()
                 : (ec == std::errc() ? std::errc::invalid_argument : ec);
    };
    if (parse(n_text, &n) != std::errc() || v_text.empty() ||
        v_text.find_first_of(" \t") != std::string::npos)
      throw Error(at + "expected 'n a(n)', two integers (got '" + shown(line) + "')");
    if (!out.empty() && n != out.back().in[0] + 1)
      throw Error(at + "n = " + std::to_string(n) + " does not follow " +
                  std::to_string(out.back().in[0]));
    const std::errc ev = parse(v_text, &v);
    if (ev == std::errc::result_out_of_range) break;  // the terms that fit end here
    if (ev != std::errc()) throw Error(at + "a(n) ('" + shown(v_text) + "') is not an integer");
    out.push_back({{n}, {v}});
  }
  check_count(out, file + ": ");
  return out;
}

namespace {

// An OEIS A-number: 'A' and six digits.
bool is_anumber(const std::string& s) {
  return s.size() == 7 && s[0] == 'A' &&
         std::all_of(s.begin() + 1, s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

}  // namespace

std::vector<Sequence> sequences_from_stripped(const std::string& text, const std::string& file) {
  std::vector<Sequence> out;
  const std::vector<std::string> lines = lines_of(text);
  for (size_t k = 0; k < lines.size(); ++k) {
    const std::string at = file + ":" + std::to_string(k + 1) + ": ";
    const std::string line = trimmed(lines[k]);
    if (line.empty() || line[0] == '#') continue;
    const size_t gap = line.find(' ');
    Sequence q;
    q.anumber = line.substr(0, gap);
    const std::string terms = gap == std::string::npos ? "" : trimmed(line.substr(gap));
    if (!is_anumber(q.anumber) || terms.size() < 2 || terms.front() != ',' || terms.back() != ',')
      throw Error(at + "expected 'ANNNNNN ,a0,a1,...,' (got '" + shown(line) + "')");
    size_t a = 1;
    while (a < terms.size()) {
      const size_t b = terms.find(',', a);
      const std::string t = terms.substr(a, b - a);
      Value v = 0;
      const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
      if (ec == std::errc::result_out_of_range) break;  // the terms that fit end here
      if (t.empty() || ec != std::errc() || ptr != t.data() + t.size())
        throw Error(at + q.anumber + ": term " + std::to_string(q.terms.size() + 1) + " ('" +
                    shown(t) + "') is not an integer");
      q.terms.push_back(v);
      a = b + 1;
    }
    if (q.terms.empty()) throw Error(at + q.anumber + ": no term fits in 64 bits");
    out.push_back(std::move(q));
  }
  if (out.empty()) throw Error(file + ": no sequences");
  return out;
}

std::map<std::string, std::string> names_from_file(const std::string& text,
                                                   const std::string& file) {
  std::map<std::string, std::string> out;
  const std::vector<std::string> lines = lines_of(text);
  for (size_t k = 0; k < lines.size(); ++k) {
    const std::string line = trimmed(lines[k]);
    if (line.empty() || line[0] == '#') continue;
    const size_t gap = line.find(' ');
    const std::string a = line.substr(0, gap);
    if (!is_anumber(a))
      throw Error(file + ":" + std::to_string(k + 1) + ": expected 'ANNNNNN name' (got '" +
                  shown(line) + "')");
    // a name is shown in tables: at most 200 printable characters of it
    out[a] = gap == std::string::npos ? "" : printable_excerpt(trimmed(line.substr(gap)), 200);
  }
  return out;
}

}  // namespace oops
