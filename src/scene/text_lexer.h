// Lexical rules shared by the OBJ and MTL readers (obj-mtl-spec.md §1.1, §2.1, §5.1-5.2).
// Tokens always point into the original buffer, so columns are exact even across `\`
// continuations: a logical line is a range of the buffer that may contain newlines.
#pragma once

#include <fast_float/fast_float.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace illum::lex {

inline bool isBlank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

// Skips blanks, newlines inside a continued statement, and lone `\` tokens (§5.1).
[[gnu::always_inline]] inline const char* skipBlank(const char* p, const char* e) {
  while (p < e) {
    char c = *p;
    if (isBlank(c)) {
      ++p;
    } else if (c == '\\' && (p + 1 == e || isBlank(p[1]))) {
      ++p;
    } else {
      break;
    }
  }
  return p;
}

// True when only blanks up to the end of the physical line follow `q`.
inline bool restOfPhysicalLineBlank(const char* q, const char* e) {
  while (q < e && (*q == ' ' || *q == '\t' || *q == '\r')) ++q;
  return q == e || *q == '\n';
}

// Next token of a logical line [p, e), or an empty view at the end of the statement (a token
// starting with `#` begins a trailing comment, §5.2). A continuation `\` glued to the end of a
// token is not part of it. Advances `p`.
[[gnu::always_inline]] inline std::string_view nextToken(const char*& p, const char* e) {
  p = skipBlank(p, e);
  if (p == e || *p == '#') {
    p = e;
    return {};
  }
  const char* b = p;
  while (p < e && !isBlank(*p)) ++p;
  size_t n = size_t(p - b);
  if (n > 1 && b[n - 1] == '\\' && restOfPhysicalLineBlank(p, e)) --n;
  return {b, n};
}

inline void tokenize(const char* p, const char* e, std::vector<std::string_view>& out) {
  out.clear();
  for (;;) {
    std::string_view t = nextToken(p, e);
    if (t.empty()) break;
    out.push_back(t);
  }
}

// Finds the end of the logical line that starts at `b` (exclusive, points at '\n' or `e`).
// `physicalLines` counts the lines it spans; `unterminated` is set when the last physical line
// asks for a continuation that never comes (end of buffer).
inline const char* logicalLineEnd(const char* b, const char* e, uint32_t& physicalLines,
                                  bool& unterminated) {
  physicalLines = 1;
  unterminated = false;
  const char* lineBegin = b;
  for (;;) {
    const char* nl = static_cast<const char*>(std::memchr(lineBegin, '\n', size_t(e - lineBegin)));
    const char* le = nl ? nl : e;
    const char* q = le;
    while (q > lineBegin && (q[-1] == ' ' || q[-1] == '\t' || q[-1] == '\r')) --q;
    if (q == lineBegin || q[-1] != '\\') return le;
    // continued
    if (!nl || nl + 1 >= e) {
      unterminated = true;
      return le;
    }
    ++physicalLines;
    lineBegin = nl + 1;
  }
}

// Number parsing in the C locale (fast_float); the whole token must be consumed.
[[gnu::always_inline]] inline bool parseFloat(std::string_view t, float& out) {
  const char* b = t.data();
  const char* e = b + t.size();
  if (b < e && *b == '+') ++b;  // strtod syntax allows a leading '+'
  if (b == e) return false;
  auto r = fast_float::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e;
}

inline bool parseInt(std::string_view t, int64_t& out) {
  const char* p = t.data();
  const char* e = p + t.size();
  bool neg = false;
  if (p < e && (*p == '-' || *p == '+')) neg = *p++ == '-';
  if (p == e || e - p > 18) return false;
  int64_t v = 0;
  for (; p < e; ++p) {
    unsigned d = unsigned(*p - '0');
    if (d > 9) return false;
    v = v * 10 + d;
  }
  out = neg ? -v : v;
  return true;
}

inline std::string toLower(std::string_view s) {
  std::string r(s);
  for (char& c : r)
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  return r;
}

inline std::string join(const std::vector<std::string_view>& toks, size_t first, size_t last) {
  std::string r;
  for (size_t i = first; i < last; ++i) {
    if (i > first) r += ' ';
    r.append(toks[i]);
  }
  return r;
}

// Position of `ptr` for messages: line relative to the statement start, 1-based column.
struct TextPos {
  uint32_t line = 0;
  uint32_t column = 0;
};
inline TextPos locate(const char* textBegin, const char* stmtBegin, uint32_t stmtLine,
                      const char* ptr) {
  uint32_t line = stmtLine;
  for (const char* q = stmtBegin; q < ptr; ++q) line += *q == '\n';
  const char* ls = ptr;
  while (ls > textBegin && ls[-1] != '\n') --ls;
  return {line, uint32_t(ptr - ls) + 1};
}

// Strips a UTF-8 byte order mark.
inline std::string_view stripBom(std::string_view text) {
  if (text.size() >= 3 && (unsigned char)text[0] == 0xEF && (unsigned char)text[1] == 0xBB &&
      (unsigned char)text[2] == 0xBF)
    text.remove_prefix(3);
  return text;
}

}  // namespace illum::lex
