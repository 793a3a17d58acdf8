// Texts from files oops does not control (experiment files, data files, run directories edited by
// hand): what may be stored, what may be quoted, what may reach another program. Why each rule
// exists is docs/reliability.md, "Threat model".
#pragma once

#include <string>

namespace oops {

// Whether s holds a control character: C0 (below 0x20), DEL, or C1 (U+0080..U+009F, written in
// UTF-8 as 0xC2 0x80..0x9F). A newline would end a line of a script or a terminal's line, and ESC
// starts a terminal's escape sequence: no text oops stores may hold one.
inline bool has_control_character(const std::string& s) {
  for (size_t k = 0; k < s.size(); ++k) {
    const unsigned char u = static_cast<unsigned char>(s[k]);
    if (u < 0x20 || u == 0x7f) return true;
    if (u == 0xc2 && k + 1 < s.size()) {
      const unsigned char v = static_cast<unsigned char>(s[k + 1]);
      if (v >= 0x80 && v <= 0x9f) return true;
    }
  }
  return false;
}

// The length of the UTF-8 sequence that starts at s[k] if it is a well-formed one of a character
// from U+00A0 up (no C1 control, no overlong form, no surrogate), else 0.
inline size_t utf8_letter_length(const std::string& s, size_t k) {
  const unsigned char u = static_cast<unsigned char>(s[k]);
  size_t n = u >= 0xc2 && u <= 0xdf   ? 2
             : u >= 0xe0 && u <= 0xef ? 3
             : u >= 0xf0 && u <= 0xf4 ? 4
                                      : 0;
  if (n == 0 || k + n > s.size()) return 0;
  for (size_t j = 1; j < n; ++j)
    if ((static_cast<unsigned char>(s[k + j]) & 0xc0) != 0x80) return 0;
  const unsigned char v = static_cast<unsigned char>(s[k + 1]);
  if (n == 2 && u == 0xc2 && v < 0xa0) return 0;   // C1 controls
  if (n == 3 && u == 0xe0 && v < 0xa0) return 0;   // overlong
  if (n == 3 && u == 0xed && v >= 0xa0) return 0;  // surrogates
  if (n == 4 && u == 0xf0 && v < 0x90) return 0;   // overlong
  if (n == 4 && u == 0xf4 && v >= 0x90) return 0;  // beyond U+10FFFF
  return n;
}

// At most `max` characters of s that can be quoted in a one-line message about a file that failed
// to parse: printable ASCII kept, every other byte '?', "..." where it was cut. Nothing more of a
// file than this is ever quoted, so an error cannot show what a file it was led to holds.
inline std::string printable_excerpt(const std::string& s, size_t max = 40) {
  std::string out;
  for (size_t k = 0; k < s.size() && out.size() < max; ++k) {
    const unsigned char u = static_cast<unsigned char>(s[k]);
    out += u >= 0x20 && u < 0x7f ? s[k] : '?';
  }
  return s.size() > max ? out + "..." : out;
}

// A label that may stand between single quotes in a script another program runs (gnuplot's
// plots.gp): letters, digits, UTF-8 letters and the punctuation below are kept; a quote, a
// backslash, a backquote, '@', '$', a control character or a malformed byte becomes '?'. With no
// quote and no line end inside, the label cannot end its string, so no text can become a command.
inline std::string script_safe_label(const std::string& s) {
  static const std::string kept = " .,:;_-+=()[]{}<>/|#%&*!?~^";
  std::string out;
  for (size_t k = 0; k < s.size();) {
    const unsigned char u = static_cast<unsigned char>(s[k]);
    if (u < 0x80) {
      const bool ok = (u >= '0' && u <= '9') || (u >= 'a' && u <= 'z') || (u >= 'A' && u <= 'Z') ||
                      kept.find(static_cast<char>(u)) != std::string::npos;
      out += ok ? s[k] : '?';
      ++k;
      continue;
    }
    const size_t n = utf8_letter_length(s, k);
    if (n == 0) {
      out += '?';
      ++k;
    } else {
      out.append(s, k, n);
      k += n;
    }
  }
  return out;
}

}  // namespace oops
