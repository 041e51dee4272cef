#include "texture/texture_cache.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <set>
#include <stdexcept>
#include <string_view>

#include "color/ocio_config.h"
#include "core/temp_files.h"
#include "texture/image_check.h"
#include "texture/png_decode.h"

namespace illum {

namespace fs = std::filesystem;

namespace {

constexpr uint64_t kMul = 0x9e3779b97f4a7c15ull;

uint64_t mix64(uint64_t x) {  // splitmix64 finaliser
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  x ^= x >> 31;
  return x;
}

uint64_t hashString(const std::string& s) {
  uint64_t h = 0x51ed270b27e1c3a5ull ^ s.size();
  for (unsigned char c : s) h = mix64(h ^ c) * kMul;
  return mix64(h);
}

std::string envOrEmpty(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

// Why `dir` cannot be our cache ("" when it can). It is created (0700) if missing, must then be
// a directory owned by us that neither group nor others may write (stat follows symlinks, so a
// link is judged by what it points to): anyone else able to write there could plant a .tx
// that our renders would use (reliability issue, defect 4). Finally it must be writable.
std::string cacheDirectoryProblem(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) {
    fs::create_directories(dir, ec);
    ::chmod(dir.c_str(), 0700);
  }
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return "not a directory";
  if (st.st_uid != ::getuid()) return "owned by another user";
  if (st.st_mode & (S_IWGRP | S_IWOTH)) return "writable by other users";
  fs::path probe = dir / fmt::format(".probe-{}-{}", ::getpid(), std::random_device{}());
  {
    std::ofstream f(probe);
    if (!f || !(f << "x")) return "not writable";
  }
  fs::remove(probe, ec);
  return "";
}

// The record written next to each .tx when it is made (txSumPath): its size and content hash.
// A cached .tx is reused only if it still matches (a truncated or replaced file is converted
// again).
bool matchesSum(const fs::path& tx);

bool writeSum(const fs::path& tx) {
  std::error_code ec;
  const auto size = fs::file_size(tx, ec);
  const auto hash = hashFileContent(tx);
  if (ec || !hash) return false;
  const fs::path sum = txSumPath(tx);
  // Unique per writer: threads and processes converting the same image race here.
  const fs::path tmp =
      fs::path(sum.string() + fmt::format(".{}-{}.tmp", ::getpid(), std::random_device{}()));
  const TemporaryFileGuard guard(tmp);
  {
    std::ofstream f(tmp);
    if (!f ||
        !(f << fmt::format("illum-tx {} {} {:016x}\n", kTextureCacheFormatVersion, size, *hash)))
      return false;
  }
  fs::rename(tmp, sum, ec);
  if (!ec) return true;
  std::error_code ignored;
  fs::remove(tmp, ignored);
  return matchesSum(tx);  // a concurrent writer's identical record is as good
}

bool matchesSum(const fs::path& tx) {
  std::ifstream f(txSumPath(tx));
  std::string magic;
  int version = 0;
  uintmax_t size = 0;
  std::string hash;
  if (!(f >> magic >> version >> size >> hash) || magic != "illum-tx" ||
      version != kTextureCacheFormatVersion)
    return false;
  std::error_code ec;
  if (fs::file_size(tx, ec) != size || ec) return false;
  const auto actual = hashFileContent(tx);
  return actual && fmt::format("{:016x}", *actual) == hash;
}

std::string sanitizedStem(const std::string& path) {
  std::string stem = fs::path(path).stem().string();
  for (char& c : stem)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  if (stem.size() > 48) stem.resize(48);
  return stem.empty() ? std::string("tex") : stem;
}

// The colour space a name resolves to in the config (aliases and roles allowed), or throws.
std::string canonicalColorSpace(const std::string& name) {
  const ColorConfig& cfg = colorConfig();
  auto cs = cfg.config->getColorSpace(name.c_str());
  if (!cs) throw std::runtime_error(fmt::format("unknown colour space '{}'", name));
  return cs->getName();
}

// The colour conversion of an 8- or 16-bit image through a table. Each channel value is one of
// 2^bits codes, and a processor without channel crosstalk (a transfer curve such as sRGB's, no
// matrix) turns each channel's code into the same float wherever it is: so the codes are
// converted once, as grey pixels, and every pixel looks its channels up. The same floats as
// converting pixel by pixel, without libm's powf per channel value (most of a 1024x1024
// conversion's colour step).
class CodeTable {
 public:
  // Empty (valid() false) unless `format` is 8- or 16-bit unsigned; converts() only when `proc`
  // keeps channels apart (and is not a no-op).
  CodeTable(const OIIO::TypeDesc& format, const ColorProcessor& proc) {
    if (format != OIIO::TypeDesc::UINT8 && format != OIIO::TypeDesc::UINT16) return;
    const size_t codes = format == OIIO::TypeDesc::UINT8 ? 256 : 65536;
    // The codes as the reader turned them into floats (OpenImageIO's conversion).
    std::vector<uint16_t> code16(codes);
    std::vector<uint8_t> code8(codes);
    for (size_t v = 0; v < codes; ++v) code16[v] = uint16_t(v), code8[v] = uint8_t(v);
    input_.resize(codes);
    const void* raw = format == OIIO::TypeDesc::UINT8 ? static_cast<const void*>(code8.data())
                                                      : static_cast<const void*>(code16.data());
    if (!OIIO::convert_pixel_values(format, raw, OIIO::TypeDesc::FLOAT, input_.data(),
                                    int(codes))) {
      input_.clear();
      return;
    }
    if (proc.isNoOp() || proc.cpu()->hasChannelCrosstalk()) return;
    output_.resize(codes * 3);
    for (size_t v = 0; v < codes; ++v)
      for (int c = 0; c < 3; ++c) output_[v * 3 + size_t(c)] = input_[v];
    proc.apply(output_.data(), codes, 3);
  }
  bool valid() const { return !input_.empty(); }
  bool converts() const { return !output_.empty(); }
  // The float a code reads as (OpenImageIO's conversion), and converted, as channel c (0-2).
  float value(size_t code) const { return input_[code]; }
  float converted(size_t code, int c) const { return output_[code * 3 + size_t(c)]; }

 private:
  std::vector<float> input_, output_;  // each code's float; its converted R, G, B
};

std::string srgbTextureSpace() {
  const ColorConfig& cfg = colorConfig();
  for (const char* n : {"sRGB - Texture", "srgb_tx", "sRGB", "texture_paint"})
    if (auto cs = cfg.config->getColorSpace(n)) return cs->getName();
  throw std::runtime_error("the OCIO config has no sRGB texture colour space");
}

}  // namespace

std::string chooseSourceColorSpace(const TextureRequest& request, bool floatPixels) {
  const ColorConfig& cfg = colorConfig();
  if (!request.colorspace.empty()) {
    std::string cs = canonicalColorSpace(request.colorspace);
    return isDataColorSpace(cfg, cs) ? std::string() : cs;
  }
  if (!request.colorData) return {};
  if (request.forceSrgb || !floatPixels) return srgbTextureSpace();
  return cfg.workingSpace;
}

std::optional<uint64_t> hashFileContent(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::vector<char> buf(size_t(1) << 20);  // a multiple of 8, so chunking never changes the hash
  uint64_t h = 0x2545f4914f6cdd1dull, total = 0;
  while (in) {
    in.read(buf.data(), std::streamsize(buf.size()));
    size_t n = size_t(in.gcount());
    if (n == 0) break;
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
      uint64_t w;
      std::memcpy(&w, buf.data() + i, 8);
      h = (h ^ mix64(w + total + i)) * kMul;
      h = (h << 29) | (h >> 35);
    }
    for (; i < n; ++i) h = (h ^ uint64_t(static_cast<unsigned char>(buf[i]))) * kMul;
    total += n;
  }
  if (in.bad()) return std::nullopt;
  return mix64(h ^ total);
}

// Temporaries that a killed conversion left behind (".<name>.<pid>-<n>.tmp.tx", ".sum.<pid>.tmp")
// are removed once they are a day old: by then no live conversion can own them.
void sweepStaleTemporaries(const fs::path& dir) {
  std::error_code ec;
  const auto dayAgo = fs::file_time_type::clock::now() - std::chrono::hours(24);
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    // Ours end in .tmp.tx (.tmp for records); OIIO's derived from ours in .tmp.<x>.temp.tx.
    const bool temporary =
        name.size() > 7 &&
        (name.ends_with(".tmp.tx") || name.ends_with(".tmp") || name.ends_with(".temp.tx"));
    std::error_code timeError;
    if (temporary && it->is_regular_file(timeError) &&
        fs::last_write_time(it->path(), timeError) < dayAgo && !timeError)
      fs::remove(it->path(), timeError);
  }
}

TextureCache::TextureCache(fs::path directory) {
  dir_ = directory.empty() ? defaultDirectory() : std::move(directory);
  if (std::string v = envOrEmpty("ILLUM_TEXTURE_CACHE_MAX_MB"); !v.empty()) {
    char* end = nullptr;
    errno = 0;
    const unsigned long long mb = std::strtoull(v.c_str(), &end, 10);
    if (errno == 0 && end && *end == '\0' && v[0] != '-' && mb > 0 && mb < (uint64_t(1) << 40))
      sizeLimit_ = uint64_t(mb) << 20;
    else
      limitWarning_ = fmt::format(
          "ILLUM_TEXTURE_CACHE_MAX_MB='{}' is not a size in MiB (a whole number from 1): the "
          "texture cache keeps its default limit of {} MiB",
          v, kDefaultCacheLimit >> 20);
  }
  std::string problem = cacheDirectoryProblem(dir_);
  if (problem.empty()) {
    sweepStaleTemporaries(dir_);
    return;
  }
  // An unusable cache (read-only home, sandbox, someone else's directory): a per-user
  // directory under the system temp dir, if that one is ours; else a fresh private one.
  warning_ = fmt::format("texture cache {} is {}", dir_.string(), problem);
  dir_ = fs::temp_directory_path() / fmt::format("illum-tx-{}", ::getuid());
  problem = cacheDirectoryProblem(dir_);
  if (problem.empty()) {
    warning_ += fmt::format("; using {}", dir_.string());
    return;
  }
  warning_ += fmt::format(", and so is {} ({})", dir_.string(), problem);
  std::string pattern = (fs::temp_directory_path() / "illum-tx-private-XXXXXX").string();
  if (::mkdtemp(pattern.data())) {
    dir_ = pattern;
    warning_ += fmt::format("; using the private directory {} for this run", dir_.string());
  } else {
    warning_ += "; textures cannot be converted";
  }
}

void TextureCache::keepWithinSizeLimit() {
  struct Entry {
    fs::path tx;
    uintmax_t bytes;
    fs::file_time_type used;  // the .sum's time: written at conversion, touched at each reuse
  };
  std::vector<Entry> entries;
  uintmax_t total = 0;
  std::error_code ec;
  for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    // Finished entries only: temporaries start with a dot.
    if (p.extension() != ".tx" || p.filename().string().starts_with(".")) continue;
    std::error_code e;
    const uintmax_t bytes = fs::file_size(p, e) + fs::file_size(txSumPath(p), e);
    if (e) continue;
    auto used = fs::last_write_time(txSumPath(p), e);
    if (e) continue;
    entries.push_back({p, bytes, used});
    total += bytes;
  }
  if (total <= sizeLimit_) return;
  std::set<fs::path> serving;  // what this cache has handed out stays
  {
    std::lock_guard lock(mutex_);
    for (const auto& [key, texture] : memo_) serving.insert(texture.txPath);
  }
  std::sort(entries.begin(), entries.end(),
            [](const Entry& a, const Entry& b) { return a.used < b.used; });
  const uintmax_t target = sizeLimit_ / 10 * 9;
  // Another render may be reading an entry it found at its start (OpenImageIO reopens files it
  // closed), so nothing used in the last day goes: the limit may then be passed for a while.
  const auto dayAgo = fs::file_time_type::clock::now() - std::chrono::hours(24);
  for (const Entry& e : entries) {
    if (total <= target || e.used > dayAgo) break;  // (sorted: the rest are newer)
    if (serving.count(e.tx)) continue;
    std::error_code removeError;
    // The record first: an entry without one is never reused, so a reader racing this sees a
    // miss and converts again.
    fs::remove(txSumPath(e.tx), removeError);
    if (fs::remove(e.tx, removeError)) {
      total -= e.bytes;
      ++evictions_;
    }
  }
}

fs::path TextureCache::defaultDirectory() {
  if (std::string v = envOrEmpty("ILLUM_TEXTURE_CACHE"); !v.empty()) return v;
  if (std::string v = envOrEmpty("XDG_CACHE_HOME"); !v.empty()) return fs::path(v) / "illum/tx";
  if (std::string v = envOrEmpty("HOME"); !v.empty()) return fs::path(v) / ".cache/illum/tx";
  return fs::temp_directory_path() / fmt::format("illum-tx-{}", ::getuid());
}

int64_t WorkingMemoryBudget::take(int64_t bytes) {
  bytes = std::clamp<int64_t>(bytes, 0, total_);
  std::unique_lock lock(mutex_);
  freed_.wait(lock, [&] { return free_ >= bytes; });
  free_ -= bytes;
  return bytes;
}

void WorkingMemoryBudget::give(int64_t bytes) {
  {
    std::lock_guard lock(mutex_);
    free_ += bytes;
  }
  freed_.notify_all();
}

std::optional<CachedTexture> TextureCache::get(const std::string& sourcePath,
                                               const TextureRequest& request, std::string* error) {
  return find(sourcePath, request, error, /*countReuse=*/true);
}

void TextureCache::prepare(const std::vector<std::pair<std::string, TextureRequest>>& items) {
  // Each source and settings once (two maps may name one file), in the order given.
  std::vector<const std::pair<std::string, TextureRequest>*> unique;
  std::set<std::string> seen;
  for (const auto& item : items) {
    const TextureRequest& r = item.second;
    if (seen.insert(fmt::format("{}|{}|{}|{}", item.first, r.colorData, r.colorspace, r.forceSrgb))
            .second)
      unique.push_back(&item);
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, unique.size(), 1),
                    [&](const tbb::blocked_range<size_t>& range) {
                      for (size_t i = range.begin(); i != range.end(); ++i)
                        (void)find(unique[i]->first, unique[i]->second, nullptr,
                                   /*countReuse=*/false);
                    });
}

std::optional<CachedTexture> TextureCache::find(const std::string& sourcePath,
                                                const TextureRequest& request, std::string* error,
                                                bool countReuse) {
  auto fail = [&](std::string msg) -> std::optional<CachedTexture> {
    if (error) *error = std::move(msg);
    return std::nullopt;
  };
  std::error_code ec;
  if (sourcePath.empty()) return fail("no file");
  if (!fs::is_regular_file(sourcePath, ec)) return fail(fmt::format("{}: not found", sourcePath));
  const auto size = fs::file_size(sourcePath, ec);
  const auto mtime = fs::last_write_time(sourcePath, ec).time_since_epoch().count();

  // A truncated or damaged PNG/JPEG is refused, never converted and cached (OIIO reads a JPEG
  // cut short without an error), and before OpenImageIO opens it: libpng's own error handler,
  // which OpenImageIO leaves in place while reading the header, prints to stderr.
  if (std::string damage = imageFileDamage(sourcePath); !damage.empty())
    return fail(fmt::format("{}: {}", sourcePath, damage));
  // Header first: it decides the colour space and rejects absurd sizes before any pixel is read.
  OIIO::ImageSpec readConfig;
  readConfig.attribute("oiio:UnassociatedAlpha", 1);  // keep raw colour under alpha (no premult)
  auto in = OIIO::ImageInput::open(sourcePath, &readConfig);
  if (!in)
    return fail(fmt::format("{}: cannot read image: {}", sourcePath, oneLine(OIIO::geterror())));
  const OIIO::ImageSpec spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.depth != 1 || spec.nchannels <= 0 ||
      spec.width > kMaxTextureSide || spec.height > kMaxTextureSide || spec.nchannels > 16 ||
      int64_t(spec.width) * spec.height * spec.nchannels > kMaxTexturePixels) {
    return fail(fmt::format("{}: unusable image size {}x{}x{} ({} channels)", sourcePath,
                            spec.width, spec.height, spec.depth, spec.nchannels));
  }
  if (const int64_t need = textureWorkingBytes(spec.width, spec.height, spec.nchannels);
      need > kMaxTextureWorkingBytes)
    return fail(fmt::format(
        "{}: {}x{} with {} channel(s) is too large to convert: it would need about {:.1f} GiB "
        "of working memory (the limit is {} GiB); downscale the image",
        sourcePath, spec.width, spec.height, spec.nchannels, double(need) / double(1 << 30),
        kMaxTextureWorkingBytes >> 30));
  const bool floatPixels = spec.format.is_floating_point();

  CachedTexture result;
  result.sourcePath = sourcePath;
  result.width = spec.width;
  result.height = spec.height;
  result.channels = spec.nchannels;
  result.floatPixels = floatPixels;
  for (int c = 0; c < spec.nchannels; ++c) result.channelNames.push_back(spec.channel_name(c));
  try {
    result.colorspace = chooseSourceColorSpace(request, floatPixels);
  } catch (const std::exception& e) {
    return fail(fmt::format("{}: {}", sourcePath, e.what()));
  }
  const bool convert =
      !result.colorspace.empty() && result.colorspace != colorConfig().workingSpace;
  // Converted images are stored as float (linear light needs more than 8 bits); raw data keeps
  // the source format so e.g. 8-bit 128 stays exactly 128/255. (Integer images were asked for
  // as half once: OpenImageIO's TIFF writer stored them as float all the same, after a pass of
  // make_texture clamping every value to half's range, an eighth of a conversion for nothing.
  // Asking for float writes the same pixels, under a new name: the key says fmt=float.)
  const OIIO::TypeDesc outFormat = convert ? OIIO::TypeDesc::FLOAT : spec.format;

  const std::string settings = fmt::format(
      "v{}|{}|cs={}|fmt={}", kTextureCacheFormatVersion, request.colorData ? "color" : "data",
      result.colorspace.empty() ? "raw" : result.colorspace, outFormat.c_str());
  const std::string memoKey = fmt::format("{}|{}|{}|{}", sourcePath, size, mtime, settings);
  {
    std::lock_guard lock(mutex_);
    if (auto it = memo_.find(memoKey); it != memo_.end() && fs::exists(it->second.txPath, ec)) {
      CachedTexture r = it->second;
      // The first get() of an image prepare() converted is that conversion's, not a reuse.
      const bool ahead = countReuse && convertedAhead_.erase(memoKey) > 0;
      if (countReuse && !ahead) ++reuses_;
      r.reused = !ahead;
      return r;
    }
  }

  auto contentHash = hashFileContent(sourcePath);
  if (!contentHash) return fail(fmt::format("{}: cannot read file", sourcePath));
  const fs::path txPath = dir_ / fmt::format("{}-{:016x}-{:016x}.tx", sanitizedStem(sourcePath),
                                             *contentHash, hashString(settings));
  result.txPath = txPath;

  if (fs::is_regular_file(txPath, ec) && matchesSum(txPath)) {
    if (countReuse) ++reuses_;
    result.reused = true;
    // Used now: the size limit removes the entries used least recently first.
    fs::last_write_time(txSumPath(txPath), fs::file_time_type::clock::now(), ec);
  } else {
    // This conversion's share of the working memory, held until it has written the .tx.
    const int64_t held =
        budget_->take(textureWorkingBytes(spec.width, spec.height, spec.nchannels));
    struct Release {
      WorkingMemoryBudget& budget;
      int64_t bytes;
      std::atomic<int>& running;
      ~Release() {
        --running;
        budget.give(bytes);
      }
    } release{*budget_, held, concurrent_};
    for (int now = ++concurrent_, most = mostConcurrent_.load();
         now > most && !mostConcurrent_.compare_exchange_weak(most, now);) {
    }
    // Read all channels as float, sanitise, convert colour, then mip-map.
    const size_t npix = size_t(spec.width) * size_t(spec.height);
    const int nc = spec.nchannels;
    std::vector<float> pixels;
    try {
      pixels.resize(npix * size_t(nc));
    } catch (const std::bad_alloc&) {
      return fail(fmt::format("{}: image too large", sourcePath));
    }
    ColorProcessor proc;
    if (convert) {
      try {
        proc = getProcessor(result.colorspace, colorConfig().workingSpace);
      } catch (const std::exception& e) {
        return fail(fmt::format("{}: {}", sourcePath, e.what()));
      }
    }
    const bool colour = convert && !proc.isNoOp();
    // RGB = the first three channels; a grey (or grey + alpha) image converts its grey.
    const int converted = std::min(nc >= 3 ? 3 : 1, nc);
    // 8- and 16-bit images go through their codes: a whole PNG of the common layouts in one
    // pass of libpng (png_decode.h), any other as OpenImageIO reads it in its own format; then
    // each code becomes its float, and where the table converts, its colour, in one lookup.
    // Other formats, and a PNG libpng does not read cleanly, are read as floats.
    const bool integer =
        spec.format == OIIO::TypeDesc::UINT8 || spec.format == OIIO::TypeDesc::UINT16;
    std::vector<uint8_t> codes;
    int bits = 0;
    bool haveCodes = integer && std::string_view(in->format_name()) == "png" &&
                     decodePngCodes(sourcePath, spec.width, spec.height, nc, codes, &bits);
    if (!haveCodes) {
      // (A PNG's CRCs and image data first: libpng prints its errors to stderr.)
      if (std::string damage = imageFileDamage(sourcePath, /*decoding=*/true); !damage.empty())
        return fail(fmt::format("{}: {}", sourcePath, damage));
      bool read = false;
      if (integer) {
        bits = int(spec.format.size()) * 8;
        try {
          codes.resize(npix * size_t(nc) * spec.format.size());
        } catch (const std::bad_alloc&) {
          return fail(fmt::format("{}: image too large", sourcePath));
        }
        read = in->read_image(0, 0, 0, nc, spec.format, codes.data());
        haveCodes = true;
      } else {
        read = in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, pixels.data());
      }
      // The decoders' errors fail the read even when read_image itself returns true.
      if (!read || in->has_error())
        return fail(fmt::format("{}: cannot read image: {}", sourcePath, oneLine(in->geterror())));
    }
    in->close();
    // (Isolated: a thread waiting here for the other rows or blocks must not pick up another
    // image's conversion from prepare(), which could wait for the working memory this one
    // holds: a deadlock.)
    auto inParallel = [](size_t count, const auto& body) {
      tbb::this_task_arena::isolate([&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, count), [&](const auto& range) {
          for (size_t k = range.begin(); k != range.end(); ++k) body(k);
        });
      });
    };
    bool colourDone = false;
    if (haveCodes) {
      const CodeTable table(bits == 16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8,
                            colour ? proc : ColorProcessor());
      if (!table.valid()) return fail(fmt::format("{}: cannot read image", sourcePath));
      const bool lookUpColour = colour && table.converts();
      const size_t rowValues = size_t(spec.width) * size_t(nc);
      const auto* codes16 = reinterpret_cast<const uint16_t*>(codes.data());
      inParallel(size_t(spec.height), [&](size_t y) {
        for (size_t i = 0, at = y * rowValues; i < rowValues; ++i, ++at) {
          const size_t code = bits == 8 ? size_t(codes[at]) : size_t(codes16[at]);
          const int c = int(i % size_t(nc));
          pixels[at] = lookUpColour && c < converted ? table.converted(code, c) : table.value(code);
        }
      });
      colourDone = lookUpColour;
      codes = {};
    } else {
      for (float& v : pixels)
        if (!std::isfinite(v)) v = 0.0f;
    }

    if (colour && !colourDone) {
      // Block by block through a small RGB buffer, so the conversion adds no image-sized copy,
      // and the blocks on all cores: each pixel's conversion depends on that pixel alone (a 4K
      // texture's is about 0.7 s on one core).
      constexpr size_t kBlock = size_t(1) << 16;
      inParallel((npix + kBlock - 1) / kBlock, [&](size_t block) {
        std::vector<float> rgb(std::min(npix, kBlock) * 3);
        const size_t start = block * kBlock, n = std::min(kBlock, npix - start);
        for (size_t i = 0; i < n; ++i)
          for (int c = 0; c < 3; ++c)
            rgb[i * 3 + c] = pixels[(start + i) * size_t(nc) + size_t(nc >= 3 ? c : 0)];
        proc.apply(rgb.data(), n, 3);
        for (size_t i = 0; i < n; ++i)
          for (int c = 0; c < converted; ++c)
            pixels[(start + i) * size_t(nc) + size_t(c)] = rgb[i * 3 + c];
      });
    }

    OIIO::ImageSpec bufSpec(spec.width, spec.height, nc, OIIO::TypeDesc::FLOAT);
    bufSpec.channelnames = result.channelNames;
    bufSpec.alpha_channel = -1;  // alpha is data to us: never (un)premultiplied
    bufSpec.z_channel = -1;
    OIIO::ImageBuf buf(bufSpec, pixels.data());

    OIIO::ImageSpec config;
    config.set_format(outFormat);
    config.tile_width = 64;
    config.tile_height = 64;
    config.tile_depth = 1;
    config.attribute("maketx:fileformatname", "tiff");
    // Deflate at its fastest level: a third less time than the default level for a 4K texture
    // (maketx: 3.0 against 4.4 s) in a file an eighth larger; reading is no slower. None at all
    // when asked (setUncompressed): a 1024x1024 RGB conversion's make_texture 45 instead of
    // 200 ms; rendering from either file takes the same time.
    config.attribute("compression", uncompressed_ ? "none" : "zip:1");
    config.attribute("wrapmodes", "periodic,periodic");
    config.attribute("maketx:constant_color_detect", 0);
    config.attribute("maketx:monochrome_detect", 0);
    config.attribute("maketx:opaque_detect", 0);
    // No SHA-1 of the pixels in the file (a tenth of a conversion): it serves OpenImageIO's
    // duplicate detection, and our cache names each .tx by its source's content already.
    config.attribute("maketx:hash", 0);

    // Atomic publish: a unique temporary name in the same directory, then rename. Two renders
    // converting the same image at once both succeed; the last rename wins with identical bytes.
    const std::string tmpStem = fmt::format(".{}.{}-{}.tmp.", txPath.filename().string(),
                                            ::getpid(), std::random_device{}());
    const fs::path tmp = dir_ / (tmpStem + "tx");
    // A termination signal during the conversion removes it and OIIO's own temporary, which
    // make_texture writes as "<stem>.tmp.<random>.temp.tx" and renames to tmp (issue #11,
    // defect 6): the guard registers the stem in the executable's registry
    // (core/temp_files.h, shareTemporaryFiles).
    const TemporaryFileGuard guard(dir_ / tmpStem, /*prefix=*/true);
    if (!OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, buf, tmp.string(),
                                          config)) {
      fs::remove(tmp, ec);
      return fail(fmt::format("{}: cannot build texture: {}", sourcePath, OIIO::geterror()));
    }
    fs::rename(tmp, txPath, ec);
    if (ec) {
      fs::remove(tmp, ec);
      if (!fs::is_regular_file(txPath, ec))
        return fail(fmt::format("{}: cannot write {}", sourcePath, txPath.string()));
    }
    if (!writeSum(txPath))
      return fail(fmt::format("{}: cannot write {}", sourcePath, txSumPath(txPath).string()));
    ++conversions_;
  }
  {
    std::lock_guard lock(mutex_);
    memo_[memoKey] = result;
    if (!countReuse && !result.reused) convertedAhead_.insert(memoKey);
  }
  if (!result.reused) keepWithinSizeLimit();
  return result;
}

}  // namespace illum
