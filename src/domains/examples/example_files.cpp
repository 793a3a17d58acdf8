// Reading examples: inline (JSON converted from the experiment's TOML), JSONL, CSV, OEIS b-files,
// and OEIS's stripped and names files. Every
// malformed entry is one Error naming where it is; nothing is guessed.
#include <zlib.h>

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

// One line of a JSON-lines file, `at` its place ("FILE:LINE: ") for errors; deeper nesting than
// an example has is refused before it is built.
nlohmann::json json_line(const std::string& line, const std::string& at) {
  try {
    return nlohmann::json::parse(line,
                                 [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
                                   if (depth > kMaxJsonDepth)
                                     throw Error(at + "nested too deeply for an example");
                                   return true;
                                 });
  } catch (const nlohmann::json::parse_error& err) {
    throw Error(at + "invalid JSON at column " + std::to_string(err.byte));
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
    const nlohmann::json e = json_line(lines[k], at);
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

std::string gunzip(const std::string& bytes, const std::string& file, size_t max_bytes) {
  z_stream z{};
  // 15 + 32: a zlib or gzip stream, its header detected
  if (inflateInit2(&z, 15 + 32) != Z_OK) throw Error(file + ": cannot start decompressing");
  std::string out;
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  z.avail_in = static_cast<uInt>(bytes.size());
  char buf[1 << 16];
  int r = Z_OK;
  while (r != Z_STREAM_END) {
    z.next_out = reinterpret_cast<Bytef*>(buf);
    z.avail_out = sizeof buf;
    r = inflate(&z, Z_NO_FLUSH);
    if (r != Z_OK && r != Z_STREAM_END) {
      inflateEnd(&z);
      throw Error(file + ": not a whole gzip file (" + (z.msg ? z.msg : "truncated") + ")");
    }
    out.append(buf, sizeof buf - z.avail_out);
    if (out.size() > max_bytes) {
      inflateEnd(&z);
      throw Error(file + ": more than " + std::to_string(max_bytes >> 20) +
                  " MiB once decompressed");
    }
    if (r == Z_OK && z.avail_in == 0 && z.avail_out != 0) {
      inflateEnd(&z);
      throw Error(file + ": not a whole gzip file (truncated)");
    }
  }
  inflateEnd(&z);
  return out;
}

namespace {

// A PSB1 value's kind, the same on every line of a problem's files.
enum class PsbKind { INTEGER, BOOLEAN, VECTOR, PRINTED, CLASSES };

// "", or integers one a line ("4\n16"): what PSB1's printing problems output
bool printed_integers(const std::string& s, std::vector<Value>* out) {
  if (s.empty()) return true;
  size_t a = 0;
  for (;;) {
    const size_t b = std::min(s.find('\n', a), s.size());
    Value v = 0;
    const auto [ptr, ec] = std::from_chars(s.data() + a, s.data() + b, v);
    if (ec != std::errc() || ptr != s.data() + b || a == b) return false;
    if (out) out->push_back(v);
    if (b == s.size()) return true;
    a = b + 1;
  }
}

}  // namespace

std::vector<std::vector<Example>> examples_from_psb1(const std::vector<PsbFile>& files) {
  struct Row {
    nlohmann::json j;
    std::string at;  // FILE:LINE: for messages
  };
  std::vector<std::vector<Row>> rows(files.size());
  std::vector<std::string> keys;  // input1.., then output1.., in the order of their numbers
  size_t inputs = 0;
  const auto key_list = [](const nlohmann::json& j, const std::string& at, size_t* n_in) {
    std::vector<std::string> in, out;
    for (const auto& [k, v] : j.items()) {
      const bool is_in = k.rfind("input", 0) == 0, is_out = k.rfind("output", 0) == 0;
      const std::string digits = is_in ? k.substr(5) : is_out ? k.substr(6) : std::string();
      if ((!is_in && !is_out) || digits.empty() || digits[0] == '0' ||
          !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
        throw Error(at + "key '" + shown(k) + "' is no inputN or outputN");
      (is_in ? in : out).push_back(k);
    }
    const auto by_number = [](const std::string& a, const std::string& b) {
      return a.size() != b.size() ? a.size() < b.size() : a < b;
    };
    std::sort(in.begin(), in.end(), by_number);
    std::sort(out.begin(), out.end(), by_number);
    for (size_t k = 0; k < in.size(); ++k)
      if (in[k] != "input" + std::to_string(k + 1))
        throw Error(at + "the inputs are not input1..input" + std::to_string(in.size()));
    for (size_t k = 0; k < out.size(); ++k)
      if (out[k] != "output" + std::to_string(k + 1))
        throw Error(at + "the outputs are not output1..output" + std::to_string(out.size()));
    if (out.empty()) throw Error(at + "no output1");
    *n_in = in.size();
    in.insert(in.end(), out.begin(), out.end());
    return in;
  };
  for (size_t f = 0; f < files.size(); ++f) {
    const std::vector<std::string> lines = lines_of(files[f].text);
    for (size_t k = 0; k < lines.size(); ++k) {
      const std::string at = files[f].name + ":" + std::to_string(k + 1) + ": ";
      if (trimmed(lines[k]).empty()) continue;
      nlohmann::json j = json_line(lines[k], at);
      if (!j.is_object()) throw Error(at + "a PSB1 example must be an object {\"input1\": ...}");
      size_t n_in = 0;
      const std::vector<std::string> these = key_list(j, at, &n_in);
      if (keys.empty()) {
        keys = these;
        inputs = n_in;
      } else if (these != keys) {
        throw Error(at + "its keys differ from those of the first example");
      }
      rows[f].push_back({std::move(j), at});
    }
    if (rows[f].empty()) throw Error(files[f].name + ": no examples");
  }
  // each key's kind, from every line of every file
  std::vector<PsbKind> kind(keys.size());
  std::vector<std::vector<std::string>> classes(keys.size());
  for (size_t c = 0; c < keys.size(); ++c) {
    const nlohmann::json& first = rows[0][0].j[keys[c]];
    kind[c] = first.is_boolean()  ? PsbKind::BOOLEAN
              : first.is_string() ? PsbKind::PRINTED
              : first.is_array()  ? PsbKind::VECTOR
                                  : PsbKind::INTEGER;
    for (const auto& file : rows)
      for (const Row& r : file) {
        const nlohmann::json& v = r.j[keys[c]];
        if (!v.is_boolean() && !v.is_string() && !v.is_array() && !v.is_number_integer())
          throw Error(r.at + "'" + keys[c] +
                      "' must be an integer, a boolean, a vector of integers or a string (got " +
                      shown(v) + ")");
        const bool same = kind[c] == PsbKind::BOOLEAN   ? v.is_boolean()
                          : kind[c] == PsbKind::VECTOR  ? v.is_array()
                          : kind[c] == PsbKind::INTEGER ? v.is_number_integer()
                                                        : v.is_string();
        if (!same)
          throw Error(r.at + "'" + keys[c] + "' is " + shown(v) + ", of another type than on " +
                      rows[0][0].at.substr(0, rows[0][0].at.size() - 2));
        if (v.is_string()) {
          if (c < inputs)
            throw Error(r.at + "'" + keys[c] + "' is a string: string inputs are not read");
          if (kind[c] == PsbKind::PRINTED && !printed_integers(v.get<std::string>(), nullptr))
            kind[c] = PsbKind::CLASSES;
          classes[c].push_back(v.get<std::string>());
        }
      }
    std::sort(classes[c].begin(), classes[c].end());
    classes[c].erase(std::unique(classes[c].begin(), classes[c].end()), classes[c].end());
  }
  std::vector<std::vector<Example>> out(files.size());
  for (size_t f = 0; f < files.size(); ++f)
    for (const Row& r : rows[f]) {
      Example e;
      for (size_t c = 0; c < keys.size(); ++c) {
        std::vector<Value>& to = c < inputs ? e.in : e.out;
        const nlohmann::json& v = r.j[keys[c]];
        const std::string what = r.at + "'" + keys[c] + "'";
        switch (kind[c]) {
          case PsbKind::INTEGER:
            to.push_back(integer_value(v, what));
            break;
          case PsbKind::BOOLEAN:
            to.push_back(v.get<bool>() ? 1 : 0);
            break;
          case PsbKind::VECTOR:  // its elements, then its length on top
            for (const nlohmann::json& x : v) to.push_back(integer_value(x, what));
            to.push_back(static_cast<Value>(v.size()));
            break;
          case PsbKind::PRINTED: {
            std::vector<Value> printed;
            printed_integers(v.get<std::string>(), &printed);
            to.insert(to.end(), printed.begin(), printed.end());
            to.push_back(static_cast<Value>(printed.size()));
            break;
          }
          case PsbKind::CLASSES: {
            const auto& cs = classes[c];
            to.push_back(std::lower_bound(cs.begin(), cs.end(), v.get<std::string>()) - cs.begin());
            break;
          }
        }
      }
      out[f].push_back(std::move(e));
    }
  return out;
}

}  // namespace oops
