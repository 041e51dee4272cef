#include "scene/asset_search.h"

#include <fmt/format.h>

#include <algorithm>
#include <system_error>
#include <unordered_map>

#include "core/diagnostics.h"
#include "scene/text_lexer.h"

namespace illum {
namespace fs = std::filesystem;

namespace {

bool isFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

std::string normalized(std::string_view name) {
  std::string s(name);
  std::replace(s.begin(), s.end(), '\\', '/');
  return s;
}

std::string baseName(const std::string& s) {
  size_t slash = s.find_last_of('/');
  std::string b = slash == std::string::npos ? s : s.substr(slash + 1);
  // "C:foo.png"
  if (b.size() > 2 && b[1] == ':') b = b.substr(2);
  return b;
}

std::string extensionLower(std::string_view name) {
  size_t dot = name.find_last_of('.');
  size_t slash = name.find_last_of("/\\");
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash)) return {};
  return lex::toLower(name.substr(dot + 1));
}

}  // namespace

bool isWavefrontTextureName(std::string_view name) {
  // Mip-mapped (.mp?) and compiled procedural (.cx?) textures (obj-mtl-spec.md §2.6).
  std::string ext = extensionLower(name);
  return ext == "mpc" || ext == "mps" || ext == "mpb" || ext == "cxc" || ext == "cxs" ||
         ext == "cxb";
}

// Each folder is listed once per resolver, as an index from lower-case name to the first name
// (in sorted order) that folds to it: a lookup then costs one hash, where folding every name
// of the folder for each lookup made 1,000 missing maps beside 80,000 files take 12 s.
const std::unordered_map<std::string, std::string>& AssetResolver::list(const fs::path& dir) {
  auto it = listings_.find(dir);
  if (it != listings_.end()) return it->second;
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator d(dir, ec), end; !ec && d != end; d.increment(ec))
    names.push_back(d->path().filename().string());
  std::sort(names.begin(), names.end());
  std::unordered_map<std::string, std::string> index;
  for (std::string& n : names) index.try_emplace(lex::toLower(n), std::move(n));
  return listings_.emplace(dir, std::move(index)).first->second;
}

std::optional<fs::path> AssetResolver::matchInsensitive(const fs::path& dir,
                                                        std::string_view component) {
  const auto& index = list(dir);
  const auto it = index.find(lex::toLower(component));
  if (it == index.end()) return std::nullopt;
  return dir / it->second;
}

void AssetResolver::confineTo(std::vector<fs::path> roots) {
  roots_.clear();
  std::error_code ec;
  for (const fs::path& r : roots) {
    fs::path canonical = fs::weakly_canonical(fs::absolute(r), ec);
    if (!ec) roots_.push_back(canonical);
  }
}

bool AssetResolver::accept(const fs::path& p) {
  if (!isFile(p)) {
    std::error_code ec;
    if (lastNotFile_.empty() && fs::exists(p, ec)) lastNotFile_ = p.string();
    return false;
  }
  if (roots_.empty()) return true;
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(fs::absolute(p), ec);
  if (!ec)
    for (const fs::path& root : roots_) {
      auto pi = canonical.begin();
      bool inside = true;
      for (auto ri = root.begin(); ri != root.end(); ++ri, ++pi)
        if (!ri->empty() && (pi == canonical.end() || *pi != *ri)) {
          inside = false;
          break;
        }
      if (inside) return true;
    }
  if (lastOutside_.empty()) lastOutside_ = p.string();
  return false;
}

// Why a file that exists is not read (README, Security).
constexpr const char* kOutsideWhy =
    "lies outside the folders this scene may read (the scene file's, the OBJ's, the current "
    "directory and --search-path directories; --allow-outside lifts this)";

std::string AssetResolver::whyNotFound() const {
  if (!lastOutside_.empty()) return kOutsideWhy;
  if (!lastNotFile_.empty()) {
    std::error_code ec;
    return fmt::format("not found ({} is {}, not a file)", quotedPath(lastNotFile_),
                       fs::is_directory(lastNotFile_, ec) ? "a directory" : "a special file");
  }
  return "not found";
}

std::optional<fs::path> AssetResolver::find(std::string_view rawName,
                                            const std::vector<fs::path>& dirs) {
  lastOutside_.clear();
  lastNotFile_.clear();
  std::string name = normalized(rawName);
  if (name.empty()) return std::nullopt;
  fs::path asGiven(name);
  if (asGiven.is_absolute() && accept(asGiven)) return asGiven;
  // 1. relative to each directory (an absolute name makes `dir / name` the name itself)
  if (!asGiven.is_absolute())
    for (const fs::path& d : dirs)
      if (accept(d / asGiven)) return d / asGiven;
  // 2. base name (foreign absolute paths, C:\..., /Users/...)
  std::string base = baseName(name);
  if (!base.empty())
    for (const fs::path& d : dirs)
      if (accept(d / base)) return d / base;
  // 3. case-insensitive: the relative path component by component, then the base name
  for (const fs::path& d : dirs) {
    if (!asGiven.is_absolute()) {
      std::optional<fs::path> cur = d;
      for (const auto& comp : asGiven) {
        if (comp == ".") continue;
        if (comp == "..") {
          cur = *cur / "..";
          continue;
        }
        cur = matchInsensitive(*cur, comp.string());
        if (!cur) break;
      }
      if (cur && accept(*cur)) return cur;
    }
    if (!base.empty())
      if (auto m = matchInsensitive(d, base); m && accept(*m)) return m;
  }
  return std::nullopt;
}

std::optional<fs::path> AssetResolver::findTexture(std::string_view rawName,
                                                   const std::vector<fs::path>& dirs) {
  if (!isWavefrontTextureName(rawName)) return find(rawName, dirs);
  // OIIO cannot read .mp? and .cx? files: try an image with the same base name (§2.6 RI).
  std::string name = normalized(rawName);
  std::string stem = name.substr(0, name.find_last_of('.'));
  for (const char* ext : {"png", "jpg", "jpeg", "tga", "exr", "hdr", "tif", "tiff"})
    if (auto p = find(stem + "." + ext, dirs)) return p;
  return std::nullopt;
}

}  // namespace illum
