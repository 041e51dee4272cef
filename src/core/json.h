// A small JSON value for the files illum reads and writes itself (the golden cases' NAME.json):
// parse with line:column errors, look members up, and write back with members in their order.
// Non-finite numbers have no JSON form: they are written as the strings "inf", "-inf" and "nan",
// and number() reads those strings back. What dump() writes is valid UTF-8 (see jsonQuote).
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace illum {

class Json {
 public:
  enum class Type { Null, Bool, Number, String, Array, Object };

  Json() = default;
  Json(bool b) : type_(Type::Bool), bool_(b) {}
  Json(double d) : type_(Type::Number), number_(d) {}
  Json(int i) : type_(Type::Number), number_(double(i)) {}
  Json(int64_t i) : type_(Type::Number), number_(double(i)) {}
  Json(uint64_t i) : type_(Type::Number), number_(double(i)) {}
  Json(uint32_t i) : type_(Type::Number), number_(double(i)) {}
  Json(float f) : type_(Type::Number), number_(double(f)) {}
  Json(const char* s) : type_(Type::String), string_(s) {}
  Json(std::string s) : type_(Type::String), string_(std::move(s)) {}
  static Json array() { return Json(Type::Array); }
  static Json object() { return Json(Type::Object); }

  Type type() const { return type_; }
  bool isNull() const { return type_ == Type::Null; }
  bool isString() const { return type_ == Type::String; }
  bool isArray() const { return type_ == Type::Array; }
  bool isObject() const { return type_ == Type::Object; }
  bool isNumber() const;  // a number, or one of the strings "inf", "-inf", "nan"

  bool boolean(bool fallback = false) const { return type_ == Type::Bool ? bool_ : fallback; }
  double number(double fallback = NAN) const;
  const std::string& string() const { return string_; }

  // Arrays.
  const std::vector<Json>& items() const { return items_; }
  void push(Json v) { items_.push_back(std::move(v)); }

  // Objects: members in the order they were read or set.
  const std::vector<std::pair<std::string, Json>>& members() const { return members_; }
  const Json* find(std::string_view key) const;
  // The member `key` (added as null when absent; the value becomes an object if it was null).
  Json& operator[](std::string_view key);
  void erase(std::string_view key);

  // The strings of an array member (non-strings skipped); empty when absent.
  std::vector<std::string> strings(std::string_view key) const;

  // Pretty-printed with two-space indentation; arrays of scalars stay on one line.
  std::string dump() const;
  // On one line without spaces or a final newline (JSON Lines: one event per line).
  std::string compactDump() const;

  // "" on success, else "line L, column C: what".
  static std::string parse(std::string_view text, Json& out);

 private:
  explicit Json(Type t) : type_(t) {}
  void dumpTo(std::string& out, int indent) const;

  Type type_ = Type::Null;
  bool bool_ = false;
  double number_ = 0;
  std::string string_;
  std::vector<Json> items_;
  std::vector<std::pair<std::string, Json>> members_;
};

// `s` as a JSON string literal, quotes included: valid JSON and UTF-8 whatever bytes `s` holds
// (control characters as \u00XX, a byte that is not UTF-8 as the text \xNN).
std::string jsonQuote(std::string_view s);

}  // namespace illum
