// The environment: radiance arriving from infinitely far away, either uniform or a lat-long
// (equirectangular) map, +Y up, whose centre column looks towards -Z; rotated about +Y.
// Maps are importance sampled by luminance x sin(theta).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/math.h"
#include "film/image.h"
#include "lights/distribution.h"

namespace illum {

// One sample of the environment for the u it was drawn with: ok false when sample() would
// return false.
struct EnvironmentSample {
  Vec2f u;
  Vec3f direction, radiance;
  float pdf = 0;
  bool ok = false;
};

class Environment {
 public:
  Environment() = default;
  static Environment uniform(const Vec3f& radiance);
  // Reads a lat-long map into `out`. Returns "" or why the image cannot be used (`out` is then
  // inactive).
  static std::string fromMap(const std::filesystem::path& path, float intensity,
                             float rotationDegrees, Environment& out);
  // A lat-long image already in memory (e.g. the lookdev studio, lookdev/studio_environment.h);
  // `encoded`: its values are display-encoded sRGB (else linear). Inactive when it is empty.
  static Environment fromImage(const ImageRGBA& image, bool encoded, float intensity,
                               float rotationDegrees);

  // Turns the environment to `degrees` about +Y (as fromMap's rotation; not cumulative).
  void setRotation(float degrees);

  bool active() const { return active_; }
  // A uniform radiance (no map): sampled uniformly over the sphere.
  bool isUniform() const { return active_ && texels_.empty(); }
  const Vec3f& uniformRadiance() const { return color_; }
  int mapWidth() const { return width_; }
  int mapHeight() const { return height_; }

  Vec3f radiance(const Vec3f& direction) const;
  // Solid-angle density of sample() for `direction`.
  float pdf(const Vec3f& direction) const;
  // Both for one direction, converted to map coordinates once (a ray that escaped after a
  // scattering vertex needs both for MIS). The same values as radiance() and pdf().
  Vec3f radiance(const Vec3f& direction, float* pdf) const;
  // radiance(direction, &pdf) for directions[0, n) at once, eight lanes at a time
  // (lights/environment_lanes.h): the same values.
  void radianceMany(const Vec3f* directions, int n, Vec3f* radiance, float* pdf) const;
  bool sample(Vec2f u, Vec3f* direction, Vec3f* radiance, float* pdf) const;
  // sample() for u[0, n) at once, eight lanes at a time (lights/environment_lanes.h): the same
  // values.
  void sampleMany(const Vec2f* u, int n, EnvironmentSample* out) const;
  // Mean radiance luminance over the sphere (for light selection by power).
  float averageLuminance() const { return averageLuminance_; }

  // A map's tables, for the lane-parallel sampler that repeats sample()'s arithmetic
  // (lights/environment_lanes.h). Only for a map (not isUniform()).
  struct MapTables {
    const float* texels;  // RGB per texel, rows of width
    int width, height;
    float cosRot, sinRot;
    Distribution2D::Tables distribution;
  };
  MapTables mapTables() const {
    static_assert(sizeof(Vec3f) == 3 * sizeof(float));
    return {&texels_[0].x, width_, height_, cosRot_, sinRot_, distribution_.tables()};
  }

  // Map-space conversions, exposed for tests.
  Vec2f directionToUv(const Vec3f& worldDirection) const;
  Vec3f uvToDirection(Vec2f uv) const;

 private:
  size_t texelIndex(Vec2f uv) const;
  Vec3f texel(Vec2f uv) const;
  // sample()'s result for the map sample uv of density mapPdf.
  bool finishSample(Vec2f uv, float mapPdf, Vec3f* direction, Vec3f* L, float* pdfOut) const;
  float pdfAt(Vec2f uv) const;

  bool active_ = false;
  Vec3f color_{0.0f};
  int width_ = 0, height_ = 0;
  std::vector<Vec3f> texels_;
  Distribution2D distribution_;
  float cosRot_ = 1, sinRot_ = 0;
  float averageLuminance_ = 0;
};

}  // namespace illum
