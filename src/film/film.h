// The render's running sums: per pixel, in double precision, the sums over the samples done so
// far. Samples are added in sample order (a pass adds samples [begin, end) of every pixel after
// all the samples before begin), so the film after N samples is the same bits however the work
// was cut into passes, tiles, batches or threads (DESIGN.md §7). It is also what a checkpoint
// of an interrupted render would hold.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "film/image.h"

namespace illum {

struct PixelSums {
  double r = 0, g = 0, b = 0;
  double a = 0;  // camera-ray coverage of the samples that did not meet the matte
  // Shadow matte (illum 10): the light sums of the samples whose camera ray met it.
  double matteUnshadowed = 0, matteShadowed = 0;
  uint32_t matteSamples = 0;
};

class Film {
 public:
  Film() = default;
  Film(int width, int height)
      : width_(width), height_(height), sums_(size_t(width) * size_t(height)) {}

  int width() const { return width_; }
  int height() const { return height_; }
  PixelSums& at(int x, int y) { return sums_[size_t(y) * size_t(width_) + size_t(x)]; }
  const PixelSums& at(int x, int y) const { return sums_[size_t(y) * size_t(width_) + size_t(x)]; }
  // Samples per pixel added so far (every pixel has the same count).
  int samples() const { return samples_; }
  void setSamples(int n) { samples_ = n; }

  // The estimate after samples() samples: the mean radiance, and alpha = coverage, where the
  // shadow matte's alpha is 1 - shadowed / unshadowed light as a ratio of the pixel's sums
  // (obj-mtl-spec.md §2.3.5).
  ImageRGBA resolve() const {
    ImageRGBA image(width_, height_);
    if (samples_ <= 0) return image;
    const double inv = 1.0 / samples_;
    for (int y = 0; y < height_; ++y)
      for (int x = 0; x < width_; ++x) {
        const PixelSums& s = at(x, y);
        float* px = image.at(x, y);
        px[0] = float(s.r * inv);
        px[1] = float(s.g * inv);
        px[2] = float(s.b * inv);
        double a = s.a;
        if (s.matteSamples > 0 && s.matteUnshadowed > 0)
          a += s.matteSamples * std::clamp(1.0 - s.matteShadowed / s.matteUnshadowed, 0.0, 1.0);
        px[3] = float(a * inv);
      }
    return image;
  }

 private:
  int width_ = 0, height_ = 0;
  int samples_ = 0;
  std::vector<PixelSums> sums_;
};

}  // namespace illum
