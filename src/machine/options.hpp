// A domain's options (the `options` table of an experiment's [[tasks]] entry), declared once:
// each option's name, the kind of value it takes, what it means, and where it goes in the
// domain's configuration C. One reader checks a table against the declarations (docs/domains.md,
// the contract's `configure` and `options`), so every domain refuses an unknown name with the list
// of known ones and a bad value with the option's name and the kind it must be, in the same words.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/types.hpp"

namespace oops {

// An option as `oops options DOMAIN` lists it.
struct OptionInfo {
  std::string name, kind, doc;
  std::string default_value;  // as it would be written in the table ("" if none is shown)
};

template <class C>
struct OptionSpec {
  std::string name;
  std::string kind;  // what the value must be, as an error says it ("an integer in 1..10")
  std::string doc;   // what it means
  // Reads a value that has the option's JSON type into c; returns false if it is not of its kind.
  std::function<bool(const nlohmann::json& v, C& c)> read;
  // The option's value in c, as TOML would write it (none: not shown).
  std::function<std::string(C c)> show = nullptr;
};

template <class C>
class OptionSchema {
 public:
  OptionSchema(std::string domain, std::vector<OptionSpec<C>> options)
      : domain_(std::move(domain)), options_(std::move(options)) {}

  // Reads every key of `table` (an object) into c; throws Error on an undeclared key or a value
  // not of its option's kind.
  void read(const nlohmann::json& table, C& c) const {
    if (!table.is_object()) throw Error(domain_ + " options must be a table");
    for (const auto& [key, v] : table.items())
      if (!read_one(key, v, c)) throw unknown(key);
  }
  // Reads the option `key` if it is declared (false if not); throws Error on a bad value.
  bool read_one(const std::string& key, const nlohmann::json& v, C& c) const {
    for (const OptionSpec<C>& o : options_) {
      if (o.name != key) continue;
      if (!o.read(v, c)) throw Error(domain_ + " option '" + key + "' must be " + o.kind);
      return true;
    }
    return false;
  }
  // The error for an undeclared key, listing the declared ones (and `more` before them).
  Error unknown(const std::string& key, const std::string& more = "") const {
    std::string names = more;
    for (const OptionSpec<C>& o : options_) names += (names.empty() ? "" : ", ") + o.name;
    return Error("unknown " + domain_ + " option '" + key + "' (" + names + ")");
  }
  // The options, each with its value in `defaults` (none shown if null).
  std::vector<OptionInfo> describe(const C* defaults) const {
    std::vector<OptionInfo> out;
    for (const OptionSpec<C>& o : options_)
      out.push_back({o.name, o.kind, o.doc, defaults && o.show ? o.show(*defaults) : ""});
    return out;
  }

 private:
  std::string domain_;
  std::vector<OptionSpec<C>> options_;
};

// The common kinds. `field` maps the configuration to the value's place in it (a lambda
// returning a reference), so that options may sit in nested structs.
template <class C, class Field>
OptionSpec<C> integer_option(std::string name, int64_t lo, int64_t hi, Field field,
                             std::string doc) {
  return {std::move(name), "an integer in " + std::to_string(lo) + ".." + std::to_string(hi),
          std::move(doc),
          [=](const nlohmann::json& v, C& c) {
            if (!v.is_number_integer() || v.get<int64_t>() < lo || v.get<int64_t>() > hi)
              return false;
            auto& out = field(c);
            out = static_cast<std::remove_reference_t<decltype(out)>>(v.get<int64_t>());
            return true;
          },
          [=](C c) { return std::to_string(field(c)); }};
}

// A number with `valid` its range (NaN is refused by every range), `range` what the error says.
template <class C, class Field, class Valid>
OptionSpec<C> number_option(std::string name, std::string range, Valid valid, Field field,
                            std::string doc) {
  return {std::move(name), "a number " + range, std::move(doc),
          [=](const nlohmann::json& v, C& c) {
            if (!v.is_number() || !valid(v.get<double>())) return false;
            field(c) = v.get<double>();
            return true;
          },
          [=](C c) { return nlohmann::json(field(c)).dump(); }};
}

template <class C, class Field>
OptionSpec<C> text_option(std::string name, Field field, std::string doc) {
  return {std::move(name), "a string", std::move(doc),
          [=](const nlohmann::json& v, C& c) {
            if (!v.is_string()) return false;
            field(c) = v.get<std::string>();
            return true;
          },
          [=](C c) { return nlohmann::json(field(c)).dump(); }};
}

template <class C, class Field>
OptionSpec<C> flag_option(std::string name, Field field, std::string doc) {
  return {std::move(name), "true or false", std::move(doc),
          [=](const nlohmann::json& v, C& c) {
            if (!v.is_boolean()) return false;
            field(c) = v.get<bool>();
            return true;
          },
          [=](C c) { return std::string(field(c) ? "true" : "false"); }};
}

// One of a few words, each standing for a value.
template <class C, class T, class Field>
OptionSpec<C> choice_option(std::string name, std::vector<std::pair<std::string, T>> choices,
                            Field field, std::string doc) {
  std::string kind;
  for (size_t k = 0; k < choices.size(); ++k)
    kind += (k == 0                    ? ""
             : k + 1 == choices.size() ? " or "
                                       : ", ") +
            ("\"" + choices[k].first) + "\"";
  return {std::move(name), kind, std::move(doc),
          [=](const nlohmann::json& v, C& c) {
            if (!v.is_string()) return false;
            for (const auto& [word, value] : choices)
              if (v.get<std::string>() == word) {
                field(c) = value;
                return true;
              }
            return false;
          },
          [=](C c) {  // a copy: `field` gives a place to write to
            for (const auto& [word, value] : choices)
              if (field(c) == value) return "\"" + word + "\"";
            return std::string();
          }};
}

}  // namespace oops
