// Lexical rules shared by the OBJ and MTL readers (obj-mtl-spec.md §1.1, §2.1, §5.1-5.2).
// Tokens always point into the original buffer, so columns are exact even across `\`
// continuations: a logical line is a range of the buffer that may contain newlines.
#pragma once

#include <fast_float/fast_float.h>

#include <algorithm>
#include <bit>
#include <cmath>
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

// For a logical line [b, e) that spans `physicalLines` lines: when it is a comment that a final
// '\\' continued (a Windows folder, say) into a line with something on it, the start of the
// first such line, where the warning kContinuedComment goes (§1.1 continues every line; the
// statement lost is otherwise unseen); else nullptr. Both parsers give it.
inline const char* continuedCommentLine(const char* b, const char* e, uint32_t physicalLines) {
  if (physicalLines < 2) return nullptr;
  while (b < e && (*b == ' ' || *b == '\t')) ++b;
  if (b == e || *b != '#') return nullptr;
  for (const char* nl = static_cast<const char*>(std::memchr(b, '\n', size_t(e - b))); nl;
       nl = static_cast<const char*>(std::memchr(nl + 1, '\n', size_t(e - nl - 1)))) {
    const char* q = nl + 1;
    while (q < e && (*q == ' ' || *q == '\t' || *q == '\r' || *q == '\\')) ++q;
    if (q < e && *q != '\n') return nl + 1;
  }
  return nullptr;
}
inline constexpr const char* kContinuedComment =
    "this line continues the comment before it, which ends in '\\', and is not read "
    "(obj-mtl-spec.md §1.1)";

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
  // strtod syntax allows one leading sign: '+' is skipped here, and a second sign after it
  // ("+-1", which fast_float alone would read as -1) makes the token a bad number like "-+1".
  if (b < e && *b == '+' && ++b < e && *b == '-') return false;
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

// ---- plain-line fast paths ---------------------------------------------------------------
// Readers may try the common, simple form of a statement first and fall back to the token
// rules above when these helpers decline (return false / nullptr). They accept only text the
// token rules read the same way: spaces/tabs between values, no comments or continuations.

inline bool isInlineSpace(char c) { return c == ' ' || c == '\t'; }

// Leading decimal digits of the 8 bytes at `p` (little-endian word, first char lowest): returns
// their count (8 = all digits) and their value in `value` (for fewer than 8).
[[gnu::always_inline]] inline int leadingDigits8(const char* p, uint32_t& value) {
  static_assert(std::endian::native == std::endian::little);
  uint64_t w;
  std::memcpy(&w, p, 8);
  uint64_t x = w ^ 0x3030303030303030ull;  // digit bytes become 0..9
  // A byte is no digit when its high nibble is set or it exceeds 9 (then +6 sets the nibble).
  // Carries out of such a byte only disturb later bytes, past the first non-digit.
  uint64_t nonDigit = (x | (x + 0x0606060606060606ull)) & 0xF0F0F0F0F0F0F0F0ull;
  if (!nonDigit) return 8;
  int n = std::countr_zero(nonDigit) >> 3;
  if (n == 0) return 0;
  x <<= 64 - 8 * n;  // only the digits remain, as leading zeros before them
  // Combine neighbours: 8 x 1 digit -> 4 x 2 -> 2 x 4 -> one 8-digit value.
  x = (x * 10 + (x >> 8)) & 0x00FF00FF00FF00FFull;
  x = (x * 100 + (x >> 16)) & 0x0000FFFF0000FFFFull;
  x = (x * 10000 + (x >> 32)) & 0xFFFFFFFFull;
  value = uint32_t(x);
  return n;
}

// The digits of an OBJ index at `q`, without sign: at least one, and a value of at most
// INT32_MAX. Advances `q` past them. (The one index reader: the fast paths and the general path
// of the OBJ parser differ only in what they accept around it.)
[[gnu::always_inline]] inline bool indexDigits(const char*& q, const char* e, uint32_t& value) {
  if (e - q >= 8) {
    const int n = leadingDigits8(q, value);
    if (n == 0) return false;
    if (n < 8) {
      q += n;
      return true;
    }
  }
  const char* d = q;
  uint64_t v = 0;
  while (q < e && unsigned(*q - '0') <= 9) {
    v = v * 10 + unsigned(*q - '0');
    if (v > uint64_t(INT32_MAX)) return false;
    ++q;
  }
  if (q == d) return false;
  value = uint32_t(v);
  return true;
}

// `[-]digits.digits` (at most 15 digits, no exponent) without a library call. The value is
// the exactly rounded quotient m / 10^k in double, then rounded to float; that double rounding
// equals direct rounding unless the double lies exactly halfway between two floats: then
// `halfway` is set and `out` must not be used (a flag, not a branch, keeps the division off the
// critical path). Returns the end of the number, or nullptr (the caller uses fast_float).
[[gnu::always_inline]] inline const char* shortDecimal(const char* p, const char* e, float& out,
                                                       bool& halfway) {
  if (e - p < 20) return nullptr;  // room for the 8-byte reads below
  bool neg = *p == '-';
  p += neg;
  uint32_t whole, frac = 0;
  int nw = leadingDigits8(p, whole);
  if (nw == 0 || nw == 8) return nullptr;
  p += nw;
  int nf = 0;
  if (*p == '.') {
    nf = leadingDigits8(p + 1, frac);
    if (nf == 0 || nf == 8) return nullptr;
    p += 1 + nf;
  }
  static constexpr double kPow10[] = {1, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7};
  uint64_t m = uint64_t(whole) * uint64_t(kPow10[nf]) + frac;  // < 10^15: exact in double
  double d = double(m) / kPow10[nf];
  uint64_t bits;
  std::memcpy(&bits, &d, 8);
  halfway |= (bits & 0x1FFFFFFFull) == 0x10000000ull;  // low 29 of 52 bits: half a float ulp
  out = float(neg ? -d : d);
  return p;
}

// Skips spaces and tabs only.
[[gnu::always_inline]] inline const char* skipInlineSpace(const char* p, const char* e) {
  while (p < e && isInlineSpace(*p)) ++p;
  return p;
}

// True when `p` ends a plain value: a blank that is not a continuation, or the end.
[[gnu::always_inline]] inline bool atValueEnd(const char* p, const char* e) {
  return p == e || isInlineSpace(*p) || *p == '\r' || *p == '\n';
}

// When only blanks remain on the physical line at `p`, returns the start of the next line (or
// `e`); otherwise nullptr (more text, a comment, or a `\` continuation).
[[gnu::always_inline]] inline const char* plainLineEnd(const char* p, const char* e) {
  while (p < e && (isInlineSpace(*p) || *p == '\r')) ++p;
  if (p == e) return e;
  return *p == '\n' ? p + 1 : nullptr;
}

// Up to `cap` finite numbers, parsed in place, up to the end of a plain line. Returns the start
// of the next line and sets `count`, or nullptr when the line is not that simple.
[[gnu::always_inline]] inline const char* plainFloats(const char* p, const char* e, float* out,
                                                      int cap, int& count) {
  count = 0;
  bool halfway = false;
  for (;;) {
    p = skipInlineSpace(p, e);
    if (p == e || *p == '\r' || *p == '\n') return halfway ? nullptr : plainLineEnd(p, e);
    if (count == cap) return nullptr;
    float v;
    const char* end = shortDecimal(p, e, v, halfway);
    if (!end || !atValueEnd(end, e)) {
      auto r = fast_float::from_chars(p, e, v);  // no leading '+': the token path handles it
      if (r.ec != std::errc() || !atValueEnd(r.ptr, e) || !std::isfinite(v)) return nullptr;
      end = r.ptr;
    }
    out[count++] = v;
    p = end;
  }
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

// File names as written in `mtllib`, `call` and texture statements (§4.10): double quotes group
// blanks into a name and are removed, a `\` before a blank makes the blank part of the name, any
// other `\` becomes `/` (Windows exporters). Blanks outside quotes separate names, unless `whole`
// (the text is one name, as in a texture statement). A lone `\` is no name; an empty pair of
// quotes is an empty name. `end` is the offset just past the name in `text`.
struct FileName {
  std::string name;
  size_t end = 0;
};
inline std::vector<FileName> fileNames(std::string_view text, bool whole = false) {
  std::vector<FileName> names;
  std::string cur;
  bool quoted = false, have = false;
  auto finish = [&](size_t end) {
    if (have && cur != "\\") {
      std::replace(cur.begin(), cur.end(), '\\', '/');
      names.push_back({cur, end});
    }
    cur.clear();
    have = false;
  };
  for (size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (ch == '\\' && i + 1 < text.size() && (text[i + 1] == ' ' || text[i + 1] == '\t')) {
      cur += text[++i];
      have = true;
    } else if (ch == '"') {
      quoted = !quoted;
      have = true;
    } else if (!quoted && !whole && isBlank(ch)) {
      finish(i);
    } else {
      cur += ch;
      have = true;
    }
  }
  finish(text.size());
  return names;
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
