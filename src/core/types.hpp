// Small types shared by every part of oops.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "core/safe_text.hpp"

namespace oops {

using Value = int64_t;  // a tape cell; arithmetic overflow is illegal use (halts the prefix)
using Token = int32_t;  // an instruction number, 1..max_token
using Addr = int64_t;   // unified code address: a > 0 is q[a]; a < 0 is the data-stack cell ds[-a]
using Time = int64_t;   // virtual time in the cost model's units, never wall-clock time

// A configuration, program text or file that cannot be used. The message names what is wrong, on
// one line (docs/reliability.md, "One-line errors"): a control character it quotes from the input
// (a newline in a declaration, say) is written as an escape, \n, \t or \xNN.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(one_line(what)) {}
  explicit Error(const char* what) : Error(std::string(what)) {}

 private:
  static std::string one_line(const std::string& s) {
    std::string r;
    for (size_t k = 0; k < s.size(); ++k) {
      const char c = s[k];
      const unsigned char u = static_cast<unsigned char>(c);
      // a message is valid UTF-8 (Python decodes it): a byte outside a well-formed sequence, such
      // as the \xff of a program text, is written as an escape too
      const size_t letter = u >= 0x80 ? utf8_letter_length(s, k) : 0;
      if (letter > 0) {
        r.append(s, k, letter);
        k += letter - 1;
      } else if (u >= 0x20 && u < 0x7f) {
        r += c;
      } else if (c == '\n') {
        r += "\\n";
      } else if (c == '\t') {
        r += "\\t";
      } else {
        static const char hex[] = "0123456789abcdef";
        r += "\\x";
        r += hex[u >> 4];
        r += hex[u & 15];
      }
    }
    return r;
  }
};

}  // namespace oops
