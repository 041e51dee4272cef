#include "core/json.h"

#include <fmt/format.h>

#include <cstdlib>
#include <stdexcept>

#include "core/utf8.h"

namespace illum {

bool Json::isNumber() const {
  if (type_ == Type::Number) return true;
  return type_ == Type::String && (string_ == "inf" || string_ == "-inf" || string_ == "nan");
}

double Json::number(double fallback) const {
  if (type_ == Type::Number) return number_;
  if (type_ == Type::String) {
    if (string_ == "inf") return INFINITY;
    if (string_ == "-inf") return -INFINITY;
    if (string_ == "nan") return NAN;
  }
  return fallback;
}

const Json* Json::find(std::string_view key) const {
  for (const auto& [k, v] : members_)
    if (k == key) return &v;
  return nullptr;
}

Json& Json::operator[](std::string_view key) {
  if (type_ == Type::Null) type_ = Type::Object;
  for (auto& [k, v] : members_)
    if (k == key) return v;
  members_.emplace_back(std::string(key), Json());
  return members_.back().second;
}

void Json::erase(std::string_view key) {
  for (auto it = members_.begin(); it != members_.end(); ++it)
    if (it->first == key) {
      members_.erase(it);
      return;
    }
}

std::vector<std::string> Json::strings(std::string_view key) const {
  std::vector<std::string> out;
  if (const Json* a = find(key))
    for (const Json& v : a->items())
      if (v.isString()) out.push_back(v.string());
  return out;
}

// Always valid JSON and UTF-8, whatever bytes `s` holds (names and paths come from files):
// control characters (C0, DEL, C1) are \u00XX escapes, and a byte that is not part of a
// well-formed UTF-8 sequence becomes the text \xNN (written "\\xNN"), the form the warnings use
// (core/diagnostics.h excerpt()), rather than U+FFFD, so the byte stays visible.
std::string jsonQuote(std::string_view s) {
  std::string out = "\"";
  for (size_t i = 0; i < s.size();) {
    const Utf8Sequence seq = utf8SequenceAt(s, i);
    if (seq.length == 0) {
      out += fmt::format("\\\\x{:02x}", static_cast<unsigned char>(s[i]));
      ++i;
      continue;
    }
    switch (seq.code) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (isControlCharacter(seq.code))
          out += fmt::format("\\u{:04x}", seq.code);
        else
          out.append(s.substr(i, seq.length));
    }
    i += seq.length;
  }
  return out + "\"";
}

namespace {

bool scalar(const Json& v) { return !v.isArray() && !v.isObject(); }

std::string numberText(double d) {
  if (std::isnan(d)) return "\"nan\"";
  if (std::isinf(d)) return d > 0 ? "\"inf\"" : "\"-inf\"";
  if (d == std::floor(d) && std::abs(d) < 1e15) return fmt::format("{}", int64_t(d));
  return fmt::format("{}", d);  // shortest text that reads back as the same double
}

class Parser {
 public:
  explicit Parser(std::string_view text) : text_(text) {}

  Json document() {
    Json v = value();
    space();
    if (pos_ != text_.size()) fail("unexpected text after the value");
    return v;
  }

  std::string where(const std::string& what) const {
    int line = 1, column = 1;
    for (size_t i = 0; i < pos_ && i < text_.size(); ++i) {
      if (text_[i] == '\n')
        ++line, column = 1;
      else
        ++column;
    }
    return fmt::format("line {}, column {}: {}", line, column, what);
  }

 private:
  [[noreturn]] void fail(const std::string& what) { throw std::runtime_error(where(what)); }

  void space() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' ||
                                   text_[pos_] == '\n' || text_[pos_] == '\r'))
      ++pos_;
  }

  bool take(char c) {
    space();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }

  void expect(char c) {
    if (!take(c)) fail(fmt::format("expected '{}'", c));
  }

  bool word(std::string_view w) {
    if (text_.substr(pos_, w.size()) != w) return false;
    pos_ += w.size();
    return true;
  }

  Json value() {
    if (++depth_ > 200) fail("nested too deeply");
    space();
    if (pos_ >= text_.size()) fail("unexpected end of the text");
    Json v;
    const char c = text_[pos_];
    if (c == '{') {
      ++pos_;
      v = Json::object();
      if (!take('}')) {
        do {
          space();
          if (pos_ >= text_.size() || text_[pos_] != '"') fail("expected a member name");
          std::string key = stringLiteral();
          expect(':');
          Json member = value();
          v[key] = std::move(member);
        } while (take(','));
        expect('}');
      }
    } else if (c == '[') {
      ++pos_;
      v = Json::array();
      if (!take(']')) {
        do v.push(value());
        while (take(','));
        expect(']');
      }
    } else if (c == '"') {
      v = Json(stringLiteral());
    } else if (word("true")) {
      v = Json(true);
    } else if (word("false")) {
      v = Json(false);
    } else if (word("null")) {
      v = Json();
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      char* end = nullptr;
      const std::string copy(text_.substr(pos_, std::min<size_t>(64, text_.size() - pos_)));
      const double d = std::strtod(copy.c_str(), &end);
      const size_t used = size_t(end - copy.c_str());
      if (used == 0 || copy.find_first_of("xXnN") < used) fail("bad number");
      pos_ += used;
      v = Json(d);
    } else {
      fail(fmt::format("unexpected '{}'", c));
    }
    --depth_;
    return v;
  }

  std::string stringLiteral() {
    ++pos_;  // the opening quote
    std::string out;
    while (true) {
      if (pos_ >= text_.size()) fail("unterminated string");
      const char c = text_[pos_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) fail("control character in a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (pos_ >= text_.size()) fail("unterminated string");
      const char e = text_[pos_++];
      switch (e) {
        case '"':
        case '\\':
        case '/':
          out += e;
          break;
        case 'n':
          out += '\n';
          break;
        case 't':
          out += '\t';
          break;
        case 'r':
          out += '\r';
          break;
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'u': {
          uint32_t cp = hex4();
          if (cp >= 0xD800 && cp < 0xDC00 && word("\\u")) {
            const uint32_t low = hex4();
            cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
          }
          appendUtf8(out, cp);
          break;
        }
        default:
          fail("bad escape in a string");
      }
    }
  }

  uint32_t hex4() {
    if (pos_ + 4 > text_.size()) fail("bad \\u escape");
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) {
      const char h = text_[pos_++];
      v <<= 4;
      if (h >= '0' && h <= '9')
        v |= uint32_t(h - '0');
      else if (h >= 'a' && h <= 'f')
        v |= uint32_t(h - 'a' + 10);
      else if (h >= 'A' && h <= 'F')
        v |= uint32_t(h - 'A' + 10);
      else
        fail("bad \\u escape");
    }
    return v;
  }

  static void appendUtf8(std::string& out, uint32_t cp) {
    if (cp < 0x80) {
      out += char(cp);
    } else if (cp < 0x800) {
      out += char(0xC0 | (cp >> 6));
      out += char(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += char(0xE0 | (cp >> 12));
      out += char(0x80 | ((cp >> 6) & 0x3F));
      out += char(0x80 | (cp & 0x3F));
    } else {
      out += char(0xF0 | (cp >> 18));
      out += char(0x80 | ((cp >> 12) & 0x3F));
      out += char(0x80 | ((cp >> 6) & 0x3F));
      out += char(0x80 | (cp & 0x3F));
    }
  }

  std::string_view text_;
  size_t pos_ = 0;
  int depth_ = 0;
};

}  // namespace

void Json::dumpTo(std::string& out, int indent) const {
  const bool compact = indent < 0;  // one line, no spaces (compactDump)
  const std::string pad(compact ? 0 : size_t(indent + 2), ' '),
      close(compact ? 0 : size_t(indent), ' ');
  switch (type_) {
    case Type::Null:
      out += "null";
      return;
    case Type::Bool:
      out += bool_ ? "true" : "false";
      return;
    case Type::Number:
      out += numberText(number_);
      return;
    case Type::String:
      out += jsonQuote(string_);
      return;
    case Type::Array: {
      bool flat = true;
      for (const Json& v : items_) flat = flat && scalar(v);
      out += '[';
      for (size_t i = 0; i < items_.size(); ++i) {
        if (compact)
          out += i ? "," : "";
        else
          out += i ? (flat ? ", " : ",\n" + pad) : (flat ? "" : "\n" + pad);
        items_[i].dumpTo(out, compact ? indent : indent + 2);
      }
      if (!flat && !compact && !items_.empty()) out += "\n" + close;
      out += ']';
      return;
    }
    case Type::Object: {
      if (members_.empty()) {
        out += "{}";
        return;
      }
      if (compact) {
        out += '{';
        for (size_t i = 0; i < members_.size(); ++i) {
          if (i) out += ',';
          out += jsonQuote(members_[i].first);
          out += ':';
          members_[i].second.dumpTo(out, indent);
        }
        out += '}';
        return;
      }
      out += "{\n";
      for (size_t i = 0; i < members_.size(); ++i) {
        out += pad + jsonQuote(members_[i].first) + ": ";
        members_[i].second.dumpTo(out, indent + 2);
        out += i + 1 < members_.size() ? ",\n" : "\n";
      }
      out += close + "}";
      return;
    }
  }
}

std::string Json::dump() const {
  std::string out;
  dumpTo(out, 0);
  return out + "\n";
}

std::string Json::compactDump() const {
  std::string out;
  dumpTo(out, -1);
  return out;
}

std::string Json::parse(std::string_view text, Json& out) {
  Parser p(text);
  try {
    out = p.document();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return {};
}

}  // namespace illum
