#include "lang/language.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

namespace oops {

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

const PrimitiveInfo* find_primitive(std::string_view name) {
  // by lower-case name, made once: every word of a program text is looked up here
  static const std::map<std::string, const PrimitiveInfo*> by_name = [] {
    std::map<std::string, const PrimitiveInfo*> m;
    for (const PrimitiveInfo& p : primitives()) m.emplace(lower(p.name), &p);
    // the decl listings and the snake trace use these spellings (docs/semantics.md, "Stack
    // manipulators")
    m.emplace("pushdp", m.at("dp2ds"));
    m.emplace("intpf", m.at("intopf"));
    m.emplace("outpf", m.at("outopf"));
    return m;
  }();
  const auto it = by_name.find(lower(name));
  return it == by_name.end() ? nullptr : it->second;
}

namespace {

std::vector<std::string> split_words(std::string_view text) {
  std::vector<std::string> words;
  size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    size_t j = i;
    while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
    if (j > i) words.emplace_back(text.substr(i, j - i));
    i = j;
  }
  return words;
}

std::string trim(std::string_view s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return std::string(s.substr(a, b - a));
}

int parse_arity(const std::string& s, const std::string& decl) {
  try {
    size_t used = 0;
    int v = std::stoi(s, &used);
    if (used == s.size() && v >= -1 && v < 1000000) return v;
  } catch (const std::exception&) {
  }
  throw Error("declaration '" + decl + "': arity '" + s + "' is not an integer >= -1");
}

struct ParsedDecl {
  std::string name;
  int m, n;
  std::string body;
};

// decl(m, n, NAME, body)
ParsedDecl parse_decl(const std::string& text) {
  std::string t = trim(text);
  if (lower(t.substr(0, 5)) != "decl(" || t.back() != ')')
    throw Error("declaration '" + t + "': expected decl(m, n, NAME, body)");
  std::string inner = t.substr(5, t.size() - 6);
  std::vector<std::string> parts;
  size_t pos = 0;
  for (int k = 0; k < 3; ++k) {
    size_t comma = inner.find(',', pos);
    if (comma == std::string::npos)
      throw Error("declaration '" + t + "': expected decl(m, n, NAME, body)");
    parts.push_back(trim(inner.substr(pos, comma - pos)));
    pos = comma + 1;
  }
  parts.push_back(trim(inner.substr(pos)));
  ParsedDecl d{parts[2], parse_arity(parts[0], t), parse_arity(parts[1], t), parts[3]};
  if (d.name.empty() || split_words(d.name).size() != 1)
    throw Error("declaration '" + t + "': bad program name '" + d.name + "'");
  return d;
}

}  // namespace

Language::Language(const std::vector<std::string>& names, const std::map<std::string, Token>& pins,
                   const std::vector<std::string>& declarations,
                   const std::vector<DomainInstruction>& domain_ops, const Semantics& semantics)
    : domain_ops_(domain_ops), op_token_(static_cast<int>(Op::COUNT), 0), semantics_(semantics) {
  // what each name means, in layout order
  std::vector<TokenInfo> entries;
  for (const std::string& nm : names) {
    TokenInfo e;
    if (const PrimitiveInfo* p = find_primitive(nm)) {
      e.op = p->op;
      e.name = p->name;
    } else {
      auto it =
          std::find_if(domain_ops_.begin(), domain_ops_.end(),
                       [&](const DomainInstruction& d) { return lower(d.name) == lower(nm); });
      if (it == domain_ops_.end()) throw Error("unknown instruction '" + nm + "'");
      e.op = Op::DOMAIN;
      e.aux = static_cast<int32_t>(it - domain_ops_.begin());
      e.name = it->name;
    }
    entries.push_back(e);
  }
  std::vector<ParsedDecl> decls;
  for (const std::string& text : declarations) {
    decls.push_back(parse_decl(text));
    // a program named pushdp would be declared but never called: the name means dp2ds
    if (const PrimitiveInfo* p = find_primitive(decls.back().name);
        p && lower(p->name) != lower(decls.back().name))
      throw Error("declaration of '" + decls.back().name + "': '" + decls.back().name +
                  "' is another name of the instruction '" + p->name + "'");
    TokenInfo e;
    e.op = Op::DECLARED;
    e.aux = static_cast<int32_t>(decls.size() - 1);
    e.name = decls.back().name;
    entries.push_back(e);
  }

  // names must be unique
  std::set<std::string> seen;
  for (const TokenInfo& e : entries)
    if (!seen.insert(lower(e.name)).second)
      throw Error("instruction '" + e.name + "' appears twice in the language");
  std::map<std::string, Token> pinned;
  for (const auto& [nm, z] : pins) {
    std::string key = lower(nm);
    if (const PrimitiveInfo* p = find_primitive(nm)) key = lower(p->name);
    if (!seen.count(key)) throw Error("pinned opcode for '" + nm + "', which the language lacks");
    if (z < 1 || z > kMaxPinnedOpcode)
      throw Error("opcode " + std::to_string(z) + " for '" + nm + "' is out of range (1.." +
                  std::to_string(kMaxPinnedOpcode) + ")");
    pinned[key] = z;
  }

  // pinned entries take their numbers, the others fill the lowest free numbers in order
  std::map<Token, std::string> taken;
  for (const auto& [key, z] : pinned) {
    if (taken.count(z))
      throw Error("opcode clash: '" + taken[z] + "' and '" + key + "' both pinned to " +
                  std::to_string(z));
    taken[z] = key;
  }
  std::vector<Token> number(entries.size());
  Token next = 1;
  for (size_t i = 0; i < entries.size(); ++i) {
    auto it = pinned.find(lower(entries[i].name));
    if (it != pinned.end()) {
      number[i] = it->second;
      continue;
    }
    while (taken.count(next)) ++next;
    number[i] = next;
    taken[next] = lower(entries[i].name);
  }
  Token max_tok = taken.empty() ? 0 : taken.rbegin()->first;
  tokens_.assign(max_tok + 1, TokenInfo{});
  max_token_ = max_tok;
  for (size_t i = 0; i < entries.size(); ++i) {
    tokens_[number[i]] = entries[i];
    by_name_[lower(entries[i].name)] = number[i];
    if (entries[i].op != Op::DECLARED && entries[i].op != Op::DOMAIN)
      op_token_[static_cast<int>(entries[i].op)] = number[i];
  }
  n_tokens_ = static_cast<int>(entries.size());
  for (const TokenInfo& e : tokens_) {
    ops_.push_back(e.op);
    quoted_ops_.push_back(e.op == Op::NONE || e.op == Op::QOT ? e.op : Op::QUOTED);
    domain_handlers_.push_back(e.op == Op::DOMAIN ? domain_ops_[e.aux].handler : nullptr);
  }

  // declared programs are written consecutively from address 1 (docs/semantics.md, "Declared
  // programs")
  Addr addr = 1;
  for (const ParsedDecl& d : decls) {
    DeclaredProgram p;
    p.name = d.name;
    p.m = d.m;
    p.n = d.n;
    try {
      p.body = parse(d.body);
    } catch (const Error& e) {
      throw Error("declaration of '" + d.name + "': " + e.what());
    }
    if (p.body.empty()) throw Error("declaration of '" + d.name + "' has an empty body");
    p.start = addr;
    p.end = addr + static_cast<Addr>(p.body.size()) - 1;
    addr = p.end + 1;
    declared_.push_back(std::move(p));
  }
}

Token Language::token(std::string_view name) const {
  std::string key = lower(name);
  if (const PrimitiveInfo* p = find_primitive(name)) key = lower(p->name);
  auto it = by_name_.find(key);
  return it == by_name_.end() ? 0 : it->second;
}

std::vector<Token> Language::parse(std::string_view text) const {
  std::vector<Token> out;
  for (const std::string& w : split_words(text)) {
    Token z = token(w);
    if (z == 0) {
      // a plain number names a token directly
      bool digits = !w.empty() && std::all_of(w.begin(), w.end(), [](char c) {
        return std::isdigit(static_cast<unsigned char>(c));
      });
      if (digits && w.size() < 7 && valid(std::stol(w)))
        z = static_cast<Token>(std::stol(w));
      else
        throw Error("unknown instruction '" + w + "'");
    }
    out.push_back(z);
  }
  return out;
}

std::string Language::name(Token z) const {
  if (valid(z)) return tokens_[z].name;
  return "#" + std::to_string(z);
}

std::string Language::format(const std::vector<Token>& tokens) const {
  std::string s;
  for (Token z : tokens) {
    if (!s.empty()) s += ' ';
    s += name(z);
  }
  return s;
}

}  // namespace oops
