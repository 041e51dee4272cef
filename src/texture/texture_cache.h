// The .tx texture cache (DESIGN.md §5, ux-conventions.md §3): every source image is turned once
// into a tiled, mip-mapped TIFF (.tx, OIIO make_texture), converted to the working colour space
// with our OCIO processor BEFORE the mip levels are built (so filtering happens in linear light),
// stored under a name keyed by the image content and the conversion settings, and reused by later
// renders. Writes are atomic (temporary file + rename), so concurrent renders are safe.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace illum {

// Bumped whenever the .tx layout or conversion changes, so old cache entries are ignored.
inline constexpr int kTextureCacheFormatVersion = 2;  // 2: a .sum record beside each .tx

// Largest image accepted (either side / total pixels): bigger headers are rejected, never read.
inline constexpr int kMaxTextureSide = 1 << 15;
inline constexpr int64_t kMaxTexturePixels = int64_t(1) << 28;
// Working memory a conversion may need: the image as float (all its channels) plus OIIO's
// make_texture copy and mip chain, estimated as 2.5 times that float image. An image whose
// conversion would need more is refused with a message, never half-converted: 2 GiB allows a
// 16k x 8k grey or an 8k x 8k RGBA source.
inline constexpr int64_t kMaxTextureWorkingBytes = int64_t(2) << 30;
// The estimate above for a source of width x height x channels.
inline int64_t textureWorkingBytes(int width, int height, int channels) {
  return int64_t(width) * height * channels * int64_t(sizeof(float)) * 5 / 2;
}

struct TextureRequest {
  bool colorData = true;   // colour map (map_Ka/Kd/Ks/Ke, refl) vs data map (raw by default)
  std::string colorspace;  // `-colorspace NAME` (empty = rules below)
  bool forceSrgb = false;  // `-cc on` on a colour map
};

// How a source colour space is chosen (DESIGN.md §5):
//   1. `-colorspace NAME` wins (any OCIO name/alias/role; a data space means "no conversion");
//   2. data maps: raw;
//   3. colour maps with `-cc on`: the sRGB texture space;
//   4. colour maps: floating-point files are linear (the working space), integer files (8/16-bit)
//      are sRGB-encoded.
// Returns the OCIO colour-space name, or "" for raw (no conversion).
std::string chooseSourceColorSpace(const TextureRequest& request, bool floatPixels);

struct CachedTexture {
  std::filesystem::path txPath;  // the cached .tx (what TextureSystem opens)
  std::string sourcePath;
  std::string colorspace;  // source colour space converted from; "" = raw data (no conversion)
  int width = 0, height = 0, channels = 0;
  std::vector<std::string> channelNames;  // as in the source (R, G, B, A, Z, Y, ...)
  bool floatPixels = false;               // source pixels were floating point
  bool reused = false;                    // found in the cache (no conversion this time)
};

// Bytes that conversions running at once may take together: each holds its estimate
// (textureWorkingBytes, at most the whole budget) while it converts, and waits until that much
// is free. Thread-safe.
class WorkingMemoryBudget {
 public:
  explicit WorkingMemoryBudget(int64_t bytes) : total_(bytes), free_(bytes) {}
  // Takes min(bytes, the whole budget), waiting until it is free; returns what it took.
  int64_t take(int64_t bytes);
  void give(int64_t bytes);

 private:
  const int64_t total_;
  int64_t free_;
  std::mutex mutex_;
  std::condition_variable freed_;
};

class TextureCache {
 public:
  // Empty `directory` = defaultDirectory(). If the directory cannot be created or written, a
  // per-user directory under the system temp dir is used instead (see directory()).
  explicit TextureCache(std::filesystem::path directory = {});

  // $ILLUM_TEXTURE_CACHE, else $XDG_CACHE_HOME/illum/tx, else ~/.cache/illum/tx.
  static std::filesystem::path defaultDirectory();
  // The most the cache's .tx files may take together: $ILLUM_TEXTURE_CACHE_MAX_MB (MiB), else
  // kDefaultCacheLimit. After each conversion, the entries used least recently are removed
  // until the rest take at most nine tenths of it, never one this cache has served or any
  // used in the last day (another render may be reading it).
  static constexpr uint64_t kDefaultCacheLimit = uint64_t(10) << 30;
  uint64_t sizeLimit() const { return sizeLimit_; }
  // Conversions from now on write their .tx uncompressed (TextureSetOptions::fastConversion).
  void setUncompressed(bool uncompressed) { uncompressed_ = uncompressed; }
  void setSizeLimitForTesting(uint64_t bytes) { sizeLimit_ = bytes; }
  size_t evictions() const { return evictions_.load(); }  // .tx files removed for the limit

  // The cached texture for `sourcePath` with these settings: reused if present, converted
  // otherwise. Returns nullopt with `*error` set when the image is missing, unreadable, has an
  // unusable size, or the colour space is unknown. Thread-safe.
  std::optional<CachedTexture> get(const std::string& sourcePath, const TextureRequest& request,
                                   std::string* error);
  // Converts the images of `items` that are not cached yet, several at once (one per core, and
  // together within the working-memory budget), so that get() then finds each one at once: a
  // scene's first render converts its maps in parallel. What cannot be converted is left for
  // get() to report; nothing is counted as a reuse.
  void prepare(const std::vector<std::pair<std::string, TextureRequest>>& items);
  // For tests: the working memory that conversions running at once may take together
  // (default kMaxTextureWorkingBytes, which a single conversion never exceeds either).
  void setWorkingMemoryForTesting(int64_t bytes) {
    budget_ = std::make_unique<WorkingMemoryBudget>(bytes);
  }
  // For tests: the most conversions that have run at once.
  int mostConcurrentConversions() const { return mostConcurrent_.load(); }

  const std::filesystem::path& directory() const { return dir_; }
  // Why the requested directory was not used, and what was used instead ("" when it was).
  const std::string& directoryWarning() const { return warning_; }
  // Why $ILLUM_TEXTURE_CACHE_MAX_MB was not used ("" when it was, or is unset).
  const std::string& limitWarning() const { return limitWarning_; }
  size_t conversions() const { return conversions_.load(); }  // .tx files written by this cache
  size_t reuses() const { return reuses_.load(); }            // lookups served without writing

 private:
  std::filesystem::path dir_;
  // get() and prepare(): the latter counts no reuse.
  std::optional<CachedTexture> find(const std::string& sourcePath, const TextureRequest& request,
                                    std::string* error, bool countReuse);
  void keepWithinSizeLimit();

  std::string warning_, limitWarning_;
  uint64_t sizeLimit_ = kDefaultCacheLimit;
  std::atomic<bool> uncompressed_{false};
  std::atomic<size_t> evictions_{0};
  std::atomic<size_t> conversions_{0}, reuses_{0};
  std::atomic<int> concurrent_{0}, mostConcurrent_{0};
  std::unique_ptr<WorkingMemoryBudget> budget_ =
      std::make_unique<WorkingMemoryBudget>(kMaxTextureWorkingBytes);
  std::mutex mutex_;
  // In-process memo keyed by path + size + mtime + settings, so a file used by several maps is
  // hashed once per process.
  std::map<std::string, CachedTexture> memo_;
  std::set<std::string> convertedAhead_;  // memo keys prepare() converted, not yet got
};

// The record of a .tx's size and content hash, beside it (written at conversion).
inline std::filesystem::path txSumPath(const std::filesystem::path& tx) {
  return std::filesystem::path(tx.string() + ".sum");
}

// 64-bit content hash of a file (our own multiply-xorshift mix over 8-byte words; a cache key,
// not a cryptographic hash). nullopt when the file cannot be read.
std::optional<uint64_t> hashFileContent(const std::filesystem::path& path);

}  // namespace illum
