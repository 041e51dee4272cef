// The render's running sums: per pixel of a region of the image, the number of samples done
// and exact sums over them (core/exact_sum.h), so the film after N samples of a pixel is the
// same bits however the work was cut into passes, tiles, batches, threads, interrupted runs or
// sample ranges (DESIGN.md §7). It is what a checkpoint holds and what `illum merge` adds up.
//
// A pixel's samples are always a prefix of its sample range: samples [sampleBegin,
// sampleBegin + count) are done. Pixels may have different counts (an interrupted pass,
// adaptive sampling).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/exact_sum.h"
#include "core/math.h"
#include "film/image.h"

namespace illum {

// Pixels x0 <= x < x1, y0 <= y < y1 of the full image, y from the top (pbrt's --pixelbounds).
struct PixelRegion {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  size_t pixels() const { return size_t(width()) * size_t(height()); }
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  bool operator==(const PixelRegion&) const = default;
};

// The AOVs (arbitrary output variables) an EXR can carry besides RGBA (README, Long renders).
enum class Aov : uint8_t {
  Albedo,      // albedo.R/G/B: reflectance of the first non-delta hit (denoiser convention)
  Normal,      // N.X/Y/Z: world-space shading normal of the first non-delta hit
  Depth,       // Z: camera-space distance to the camera ray's first surface
  Position,    // P.X/Y/Z: world-space position of that surface
  Variance,    // variance.R/G/B: variance of the pixel's mean
  Spp,         // spp: samples taken in the pixel
  ObjectId,    // objectid: `o` (else `g`) name of that surface, numbered in the metadata
  MaterialId,  // materialid: its `usemtl` material, numbered in the metadata
  Count
};
inline constexpr int kAovCount = int(Aov::Count);
const char* aovName(Aov aov);  // "albedo", "normal", ...
// Parses a comma-separated list ("albedo,normal"); returns an error message or "".
std::string parseAovList(const std::string& list, uint32_t& mask);
inline uint32_t aovBit(Aov a) { return 1u << int(a); }

// Which sums the film keeps (only what the render needs: memory is per pixel).
struct FilmChannels {
  bool matte = false;     // the scene has an illum 10 shadow matte
  bool variance = false;  // squared radiance: the variance AOV and --noise-threshold
  bool albedo = false, normal = false;
  bool surface = false;  // depth and position
  bool ids = false;
  bool operator==(const FilmChannels&) const = default;
  static FilmChannels forAovs(uint32_t aovMask, bool matte, bool adaptive);
};

// What one sample adds to its pixel.
struct SampleRecord {
  Vec3f radiance{0.0f};
  float alpha = 0;  // camera-ray coverage (not counted when the camera ray met the matte)
  bool matte = false;
  float matteUnshadowed = 0, matteShadowed = 0;
  // First non-delta hit (albedo, normal) and the camera ray's first surface (depth, position,
  // ids); absent when the path met none.
  bool hasShading = false, hasSurface = false;
  Vec3f albedo{0.0f}, normal{0.0f}, position{0.0f};
  float depth = 0;
  uint32_t objectId = 0, materialId = 0;
};

// The film resolved into images: RGBA plus one float plane per AOV channel.
struct FilmImage {
  PixelRegion region;
  ImageRGBA rgba;  // region.width() x region.height()
  struct Plane {
    std::string name;  // EXR channel name: "albedo.R", "Z", ...
    std::vector<float> values;
  };
  std::vector<Plane> planes;
};

class Film {
 public:
  Film() = default;
  Film(const PixelRegion& region, const FilmChannels& channels, uint32_t sampleBegin = 0);

  // No samples again, as a new film of the same layout (its storage kept).
  void clear();

  const PixelRegion& region() const { return region_; }
  const FilmChannels& channels() const { return channels_; }
  int width() const { return region_.width(); }
  int height() const { return region_.height(); }
  size_t pixels() const { return region_.pixels(); }
  uint32_t sampleBegin() const { return sampleBegin_; }
  // Index of full-image pixel (x, y), which must be in the region.
  size_t index(int x, int y) const {
    return size_t(y - region_.y0) * size_t(width()) + size_t(x - region_.x0);
  }

  uint32_t count(size_t pixel) const { return counters_[pixel * counterStride_]; }
  // Smallest and largest count over the pixels.
  uint32_t minCount() const;
  uint32_t maxCount() const;
  uint64_t totalSamples() const;

  // Adds sample `sampleIndex` of `pixel`. Returns false (and adds nothing but the count) when
  // the radiance is NaN, infinite or above kRadianceLimit: such a sample is dropped.
  bool add(size_t pixel, uint32_t sampleIndex, const SampleRecord& r) {
    ExactSum* s = &sums_[pixel * sumStride_];
    uint32_t* c = &counters_[pixel * counterStride_];
    ++c[kCount];
    const double R = r.radiance.x, G = r.radiance.y, B = r.radiance.z;
    const bool valid = std::abs(R) < kRadianceLimit && std::abs(G) < kRadianceLimit &&
                       std::abs(B) < kRadianceLimit;  // false for NaN too
    if (r.matte && channels_.matte) {
      ++c[matteCounter_];
      s[matteSum_] += toExactFloat(r.matteUnshadowed, kRadianceFrac);
      s[matteSum_ + 1] += toExactFloat(r.matteShadowed, kRadianceFrac);
    } else {
      s[3] += toExactFloat(r.alpha, kRadianceFrac);
    }
    if (valid) {
      s[0] += toExactFloat(r.radiance.x, kRadianceFrac);
      s[1] += toExactFloat(r.radiance.y, kRadianceFrac);
      s[2] += toExactFloat(r.radiance.z, kRadianceFrac);
      if (channels_.variance)
        for (int k = 0; k < 3; ++k) {
          const double v = std::min(std::abs(double(r.radiance[k])), kSquareInputLimit);
          s[varianceSum_ + k] += toExact(v * v, kSquareFrac);
        }
    }
    if (r.hasShading) {
      if (channels_.albedo)
        for (int k = 0; k < 3; ++k)
          s[albedoSum_ + k] += toExact(std::clamp(r.albedo[k], 0.0f, 1e6f), kRadianceFrac);
      if (channels_.normal)
        for (int k = 0; k < 3; ++k) s[normalSum_ + k] += toExact(r.normal[k], kRadianceFrac);
    }
    if (r.hasSurface) {
      if (channels_.surface) {
        ++c[surfaceCounter_];
        s[surfaceSum_] += toExact(r.depth, kDistanceFrac);
        for (int k = 0; k < 3; ++k) s[surfaceSum_ + 1 + k] += toExact(r.position[k], kDistanceFrac);
      }
      if (channels_.ids && sampleIndex < c[idCounter_]) {
        c[idCounter_] = sampleIndex;
        c[idCounter_ + 1] = r.objectId;
        c[idCounter_ + 2] = r.materialId;
      }
    }
    return valid;
  }

  // Adds another film's samples of the same pixels (a sample range, or a tile of this
  // region). `other` must have the same channels and lie inside this region.
  void merge(const Film& other);

  // The estimate: mean radiance, coverage alpha (where the shadow matte's alpha is 1 -
  // shadowed / unshadowed light as a ratio of the pixel's sums, obj-mtl-spec.md §2.3.5), and
  // the AOVs of `aovMask`. Pixels with no samples are 0.
  FilmImage resolve(uint32_t aovMask) const;
  // Mean RGB and the relative standard error of the noisiest channel of each pixel's mean (for
  // --noise-threshold); needs the variance channels. Values below `floor` count as `floor`.
  double relativeError(size_t pixel, double floor) const;

  // Raw storage, for checkpoints.
  std::vector<ExactSum>& rawSums() { return sums_; }
  const std::vector<ExactSum>& rawSums() const { return sums_; }
  std::vector<uint32_t>& rawCounters() { return counters_; }
  const std::vector<uint32_t>& rawCounters() const { return counters_; }

 private:
  static constexpr int kCount = 0;
  // resolve() of pixel p: its RGBA into px, its AOVs into `planes` (as `order` lays them out).
  void resolvePixel(size_t p, float* px, const std::vector<std::pair<Aov, int>>& order,
                    std::vector<FilmImage::Plane>& planes) const;
  PixelRegion region_;
  FilmChannels channels_;
  uint32_t sampleBegin_ = 0;
  // Per pixel: sumStride_ exact sums (R, G, B, A, then the optional groups at the offsets
  // below) and counterStride_ counters (count, then the optional ones).
  int sumStride_ = 4, counterStride_ = 1;
  int matteSum_ = -1, varianceSum_ = -1, albedoSum_ = -1, normalSum_ = -1, surfaceSum_ = -1;
  int matteCounter_ = -1, surfaceCounter_ = -1, idCounter_ = -1;
  std::vector<ExactSum> sums_;
  std::vector<uint32_t> counters_;
};

}  // namespace illum
