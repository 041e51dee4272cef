// Asset search (DESIGN.md §3, obj-mtl-spec.md §4.10): a name is tried relative to each base
// directory in order, then its base name in each, then case-insensitively (path components,
// then base name). Absolute names are tried as they are first.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace illum {

class AssetResolver {
 public:
  // Returns the first existing regular file, or nullopt.
  std::optional<std::filesystem::path> find(std::string_view name,
                                            const std::vector<std::filesystem::path>& dirs);

  // Like find, but for Wavefront-only texture files (.mpc/.mps/.mpb, §2.6) it looks for an
  // image with the same base name and a common extension instead.
  std::optional<std::filesystem::path> findTexture(std::string_view name,
                                                   const std::vector<std::filesystem::path>& dirs);

  // Confines every answer to these folder trees, symlinks resolved (empty: anywhere). A file
  // that exists outside them is not returned; lastOutside() then names it, so that the warning
  // can say why (the SECURITY section of README).
  void confineTo(std::vector<std::filesystem::path> roots);
  const std::string& lastOutside() const { return lastOutside_; }
  // The last find()'s first candidate that exists but is not a regular file (a directory, a
  // FIFO), "" when there was none: the warning then says so instead of "not found".
  const std::string& lastNotFile() const { return lastNotFile_; }
  // Why the last find() found nothing, for warnings: outside the read roots, a directory (or
  // other non-file) of that name, or nothing at all ("not found").
  std::string whyNotFound() const;

 private:
  bool accept(const std::filesystem::path& p);
  std::vector<std::filesystem::path> roots_;
  std::string lastOutside_, lastNotFile_;
  // Directory cache: per folder, lower-case name -> name.
  std::map<std::filesystem::path, std::unordered_map<std::string, std::string>> listings_;
  const std::unordered_map<std::string, std::string>& list(const std::filesystem::path& dir);
  std::optional<std::filesystem::path> matchInsensitive(const std::filesystem::path& dir,
                                                        std::string_view component);
};

// A Wavefront texture file (.mpc .mps .mpb .cxc .cxs .cxb), which no image library reads.
bool isWavefrontTextureName(std::string_view name);

}  // namespace illum
