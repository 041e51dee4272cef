#include "color/config_file.h"

#include <fmt/format.h>

#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace fs = std::filesystem;

namespace illum {
namespace {

fs::path executableDir() {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

std::string trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r"), e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

// A YAML scalar as written after "key:": an unquoted value up to a " #" comment, or a quoted
// one without escapes. nullopt for anything else (flow collections, escapes, block scalars).
std::optional<std::string> plainScalar(std::string v) {
  v = trim(v);
  if (v.empty()) return std::nullopt;
  if (v[0] == '"' || v[0] == '\'') {
    size_t close = v.find(v[0], 1);
    if (close == std::string::npos || v.find('\\') != std::string::npos) return std::nullopt;
    std::string rest = trim(v.substr(close + 1));
    if (!rest.empty() && rest[0] != '#') return std::nullopt;
    return v.substr(1, close - 1);
  }
  if (size_t hash = v.find(" #"); hash != std::string::npos) v = trim(v.substr(0, hash));
  if (v.empty() || std::string("[{|>&*!%@`").find(v[0]) != std::string::npos) return std::nullopt;
  return v;
}

// "key: value" at this line's indentation; nullopt when the line is not that key.
std::optional<std::string> valueOf(const std::string& line, const std::string& key) {
  std::string t = trim(line);
  if (t.rfind(key + ":", 0) != 0) return std::nullopt;
  return plainScalar(t.substr(key.size() + 1));
}

}  // namespace

std::vector<fs::path> defaultColorConfigPaths() {
  std::vector<fs::path> paths;
  fs::path exeDir = executableDir();
  if (!exeDir.empty())
    paths.push_back(
        (exeDir / ".." / "share" / "illum" / "ocio" / "config.ocio").lexically_normal());
#ifdef ILLUM_SOURCE_OCIO_CONFIG
  paths.emplace_back(ILLUM_SOURCE_OCIO_CONFIG);
#endif
  return paths;
}

ColorConfigFile selectColorConfigFile() {
  const char* env = std::getenv("OCIO");
  // The user asked for this config explicitly: failing over to ours would hide their mistake.
  if (env && *env) return {env, fmt::format("$OCIO={}", env)};
  std::string tried;
  for (const fs::path& p : defaultColorConfigPaths()) {
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return {p, p.string()};
    tried += (tried.empty() ? "" : ", ") + p.string();
  }
  throw std::runtime_error(fmt::format(
      "no OpenColorIO config found (looked in: {}); set $OCIO to a config file", tried));
}

std::optional<std::string> sceneLinearFromConfigText(const std::string& text) {
  std::istringstream in(text);
  std::string line, previous;
  bool profile = false, inRoles = false;
  std::optional<std::string> role;
  std::vector<std::string> colorSpaceNames;
  while (std::getline(in, line)) {
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const bool topLevel = line[0] != ' ' && line[0] != '\t';
    if (topLevel) {
      inRoles = t == "roles:" || t.rfind("roles: #", 0) == 0;
      if (valueOf(line, "ocio_profile_version")) profile = true;
    } else if (inRoles) {
      if (auto v = valueOf(line, "scene_linear")) {
        if (role) return std::nullopt;  // stated twice: leave it to OCIO
        role = v;
      }
    } else if (previous.find("!<ColorSpace>") != std::string::npos) {
      if (auto v = valueOf(line, "name")) colorSpaceNames.push_back(*v);
    }
    previous = t;
  }
  if (!profile || !role) return std::nullopt;
  for (const std::string& n : colorSpaceNames)
    if (n == *role) return role;
  return std::nullopt;
}

std::string configNameFromText(const std::string& text) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == ' ' || line[0] == '\t' || line[0] == '#') continue;
    if (auto v = valueOf(line, "name")) return *v;
  }
  return {};
}

std::string colorConfigLabel(const ColorConfigFile& file, const std::string& name) {
  const bool fromEnvironment = file.source.rfind("$OCIO=", 0) == 0;
  if (fromEnvironment) return name.empty() ? file.source : file.source + " (" + name + ")";
  return name.empty() ? "illum's bundled config" : name;
}

}  // namespace illum
