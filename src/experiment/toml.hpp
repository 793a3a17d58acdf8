// toml++ as oops includes it, and the one TOML parse of the experiment files and the sweep.
// Every file that uses toml++ includes it through here, so that all see the same configuration.
#pragma once

#include <cctype>
#include <stdexcept>
#include <string>

namespace oops {

// toml++ 3.3 (Debian 12) checks its own invariants with asserts that malformed input can break:
// a table header "[." reaches its key parser, which asserts that a key begins there. In a build
// with assertions that aborts, and with NDEBUG toml++ tells the optimiser to assume it (undefined
// behaviour). Here such a check throws this instead, and parse_toml() makes it an Error.
struct TomlInternalCheck : std::logic_error {
  using std::logic_error::logic_error;
};
[[noreturn]] inline void toml_internal_check_failed(const char* check) {
  throw TomlInternalCheck(check);
}

}  // namespace oops

#pragma push_macro("NDEBUG")
#undef NDEBUG
#define TOML_ASSERT(expr) \
  ((expr) ? static_cast<void>(0) : ::oops::toml_internal_check_failed(#expr))
#include <toml++/toml.h>
#pragma pop_macro("NDEBUG")

#include "core/types.hpp"

namespace oops {

// The TOML document `text`; throws Error "SOURCE:LINE: what" if it is not TOML.
inline toml::table parse_toml(const std::string& text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw Error(source + ":" + std::to_string(e.source().begin.line) + ": " +
                std::string(e.description()));
  } catch (const TomlInternalCheck&) {
    // the parser's position is lost with its check: the first table header with no key after
    // its bracket is the one case known to get there
    size_t line = 1;
    std::string where;
    for (size_t i = 0; i < text.size() && where.empty(); ++i) {
      if (text[i] == '\n') ++line;
      const bool line_start = i == 0 || text[i - 1] == '\n';
      if (!line_start) continue;
      size_t k = text.find_first_not_of(" \t", i);
      if (k == std::string::npos || text[k] != '[') continue;
      k = text.find_first_not_of(" \t[", k);
      const char c = k == std::string::npos ? '\0' : text[k];
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '"' ||
            c == '\''))
        where = ":" + std::to_string(line);
    }
    throw Error(source + where + ": a table header must begin with a key");
  }
}

}  // namespace oops
