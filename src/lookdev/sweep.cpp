#include "lookdev/sweep.h"

#include <fmt/format.h>

#include <cctype>
#include <sstream>

namespace illum {

namespace {

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = char(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

std::string trim(std::string_view s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return std::string(s.substr(a, b - a));
}

std::vector<std::string> split(std::string_view s, char sep) {
  std::vector<std::string> out;
  size_t start = 0;
  for (size_t i = 0; i <= s.size(); ++i)
    if (i == s.size() || s[i] == sep) {
      out.push_back(trim(s.substr(start, i - start)));
      start = i + 1;
    }
  return out;
}

// The statements that name one map by two keywords (obj-mtl-spec.md §2.6: bump and map_Bump,
// disp and map_disp, refl and map_refl) in one spelling, lower case.
std::string canonicalKeyword(std::string_view key) {
  std::string k = lower(key);
  if (k == "map_bump" || k == "map_disp" || k == "map_refl") k.erase(0, 4);
  return k;
}

// Texture statements whose options a sweep can set: map_* and the four without the prefix.
bool isMapKeyword(std::string_view key) {
  const std::string k = lower(key);
  return k.rfind("map_", 0) == 0 || k == "bump" || k == "disp" || k == "decal" || k == "refl";
}

bool isColorKey(std::string_view key) {
  const std::string k = lower(key);
  return k == "ka" || k == "kd" || k == "ks" || k == "ke" || k == "tf";
}

// The keyword of an MTL line (its first token), "" for blank and comment lines.
std::string keywordOf(const std::string& line) {
  std::istringstream in(line);
  std::string k;
  in >> k;
  return !k.empty() && k[0] == '#' ? std::string() : k;
}

std::string withoutComment(const std::string& line) {
  const size_t hash = line.find('#');
  std::string s = hash == std::string::npos ? line : line.substr(0, hash);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
}

// MTL takes numbers separated by blanks.
std::string mtlValue(const std::string& value) {
  std::string s = value;
  for (char& c : s)
    if (c == ',') c = ' ';
  return s;
}

}  // namespace

std::string SweepAxis::statement() const {
  const std::string k = canonicalKeyword(key);
  return option.empty() ? k : k + "." + lower(option);
}

std::string parseSweep(std::string_view spec, SweepAxis& out) {
  const size_t eq = spec.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    return fmt::format("--sweep '{}': expected KEY=V1,V2,... (e.g. Ns=10,50,200)", spec);
  }
  SweepAxis axis;
  std::string key = trim(spec.substr(0, eq));
  if (const size_t dot = key.find('.'); dot != std::string::npos) {
    axis.option = key.substr(dot + 1);
    key = key.substr(0, dot);
    if (axis.option.size() < 2 || axis.option[0] != '-' || !isMapKeyword(key)) {
      return fmt::format(
          "--sweep '{}': a texture option is written MAP.-OPTION, e.g. map_Kd.-s=1,2,4", spec);
    }
  }
  for (char c : key)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') {
      return fmt::format("--sweep '{}': '{}' is not an MTL keyword", spec, key);
    }
  if (lower(key) == "newmtl") {
    return "--sweep: newmtl cannot be swept";
  }
  axis.key = key;
  const std::string_view values = spec.substr(eq + 1);
  const bool semicolons = values.find(';') != std::string_view::npos;
  axis.values = split(values, semicolons || (axis.option.empty() && isColorKey(key)) ? ';' : ',');
  for (const std::string& v : axis.values)
    if (v.empty()) {
      return fmt::format("--sweep '{}': an empty value", spec);
    }
  out = std::move(axis);
  return {};
}

std::string applySweep(const std::string& block, const SweepAxis& axis, size_t i,
                       std::string& result, int* line) {
  std::istringstream in(block);
  std::string text, out;
  const std::string key = canonicalKeyword(axis.key);
  int number = 0, at = 0;  // block lines, 1-based; the line the swept value is on
  while (std::getline(in, text)) {
    ++number;
    const std::string k = canonicalKeyword(keywordOf(text));
    if (k == key && !axis.option.empty()) {
      out += withoutComment(text) + " " + axis.option + " " + mtlValue(axis.values[i]) + '\n';
      at = number;
      continue;
    }
    if (k == key) {
      // The first statement becomes the swept one, in its place (the other lines keep their
      // numbers); later ones go, leaving their lines blank.
      out += at ? "\n" : axis.key + " " + mtlValue(axis.values[i]) + '\n';
      if (!at) at = number;
      continue;
    }
    out += text + '\n';
  }
  if (!axis.option.empty() && !at)
    return fmt::format("--sweep {}: the material has no {} statement", axis.name(), axis.key);
  if (!at) {
    out += axis.key + " " + mtlValue(axis.values[i]) + '\n';
    at = number + 1;
  }
  if (line) *line = at;
  result = std::move(out);
  return {};
}

}  // namespace illum
