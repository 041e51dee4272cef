#include "lights/environment.h"

#include <fmt/format.h>

#include "core/srgb.h"
#include "core/warp.h"
#include "imaging/imaging.h"
#include "lights/environment_lanes.h"

namespace illum {

Environment Environment::uniform(const Vec3f& radiance) {
  Environment e;
  e.active_ = true;
  e.color_ = radiance;
  e.averageLuminance_ = luminance(radiance);
  return e;
}

std::string Environment::fromMap(const std::filesystem::path& path, float intensity,
                                 float rotationDegrees, Environment& out) {
  out = Environment();
  // EXR through OpenEXR; other formats (and unusual EXRs) through the imaging module.
  ImageRGBA image;
  ImageFileInfo info;
  if (std::string err = readImage(path, image, &info); !err.empty())
    return fmt::format("environment map: {}", err);
  if (int64_t(image.width) * image.height > (int64_t(1) << 28))
    return fmt::format("{}: unusable environment map size {}x{}", path.string(), image.width,
                       image.height);
  // Integer images are display-encoded sRGB, float images linear (DESIGN.md §5).
  out = fromImage(image, !info.floatPixels, intensity, rotationDegrees);
  return {};
}

Environment Environment::fromImage(const ImageRGBA& image, bool encoded, float intensity,
                                   float rotationDegrees) {
  Environment e;
  if (image.width <= 0 || image.height <= 0) return e;
  const int w = image.width, h = image.height;
  e.width_ = w;
  e.height_ = h;
  e.texels_.resize(size_t(w) * size_t(h));
  std::vector<float> weights(e.texels_.size());
  double lumSum = 0;
  for (int y = 0; y < h; ++y) {
    float sinTheta = std::sin(kPi * (float(y) + 0.5f) / float(h));
    for (int x = 0; x < w; ++x) {
      const float* p = image.at(x, y);
      Vec3f c(p[0], p[1], p[2]);  // grey images: R = G = B
      if (encoded) c = Vec3f(srgbToLinear(c.x), srgbToLinear(c.y), srgbToLinear(c.z));
      if (!isFinite(c)) c = Vec3f(0.0f);
      c = max(c, Vec3f(0.0f)) * intensity;
      e.texels_[size_t(y) * size_t(w) + size_t(x)] = c;
      float lum = luminance(c);
      weights[size_t(y) * size_t(w) + size_t(x)] = lum * sinTheta;
      lumSum += double(lum) * sinTheta;
    }
  }
  e.distribution_ = Distribution2D(weights, w, h);
  // Mean over the sphere: sum L sin(theta) dtheta dphi / (4 pi).
  e.averageLuminance_ = float(lumSum * (kPi / h) * (2 * kPi / w) / (4 * kPi));
  e.setRotation(rotationDegrees);
  e.active_ = true;
  return e;
}

void Environment::setRotation(float degrees) {
  const float rot = degrees * kPi / 180.0f;
  cosRot_ = std::cos(rot);
  sinRot_ = std::sin(rot);
}

Vec2f Environment::directionToUv(const Vec3f& d) const {
  // Undo the rotation about +Y.
  Vec3f m(cosRot_ * d.x - sinRot_ * d.z, d.y, sinRot_ * d.x + cosRot_ * d.z);
  // The polynomial atan2 and acos, whose bits environment_lanes.h repeats.
  float phi = simd::atan2(m.x, -m.z);
  float theta = simd::acos(std::clamp(m.y, -1.0f, 1.0f));
  float u = 0.5f + phi * kInv2Pi;
  u -= std::floor(u);
  return {std::min(u, 0x1.fffffep-1f), std::min(theta * kInvPi, 0x1.fffffep-1f)};
}

Vec3f Environment::uvToDirection(Vec2f uv) const {
  const float phi = (uv.x - 0.5f) * (2 * kPi);
  float st, ct, sp, cp;
  simd::sincos(uv.y * kPi, &st, &ct);
  simd::sincos(phi, &sp, &cp);
  Vec3f m(st * sp, ct, -st * cp);
  return {cosRot_ * m.x + sinRot_ * m.z, m.y, -sinRot_ * m.x + cosRot_ * m.z};
}

size_t Environment::texelIndex(Vec2f uv) const {
  int x = std::min(int(uv.x * float(width_)), width_ - 1);
  int y = std::min(int(uv.y * float(height_)), height_ - 1);
  return size_t(y) * size_t(width_) + size_t(x);
}

Vec3f Environment::texel(Vec2f uv) const { return texels_[texelIndex(uv)]; }

float Environment::pdfAt(Vec2f uv) const {
  float sinTheta, cosTheta;
  simd::sincos(uv.y * kPi, &sinTheta, &cosTheta);
  if (sinTheta <= 0) return 0;
  return distribution_.pdf(uv) / (2 * kPi * kPi * sinTheta);
}

Vec3f Environment::radiance(const Vec3f& direction) const {
  if (!active_) return Vec3f(0.0f);
  if (texels_.empty()) return color_;
  return texel(directionToUv(direction));
}

float Environment::pdf(const Vec3f& direction) const {
  if (!active_) return 0;
  if (texels_.empty()) return kInv4Pi;
  return pdfAt(directionToUv(direction));
}

Vec3f Environment::radiance(const Vec3f& direction, float* pdf) const {
  if (!active_) {
    *pdf = 0;
    return Vec3f(0.0f);
  }
  if (texels_.empty()) {
    *pdf = kInv4Pi;
    return color_;
  }
  const Vec2f uv = directionToUv(direction);
  *pdf = pdfAt(uv);
  return texel(uv);
}

bool Environment::sample(Vec2f u, Vec3f* direction, Vec3f* L, float* pdfOut) const {
  if (!active_) return false;
  if (texels_.empty()) {
    *direction = squareToUniformSphere(u);
    *L = color_;
    *pdfOut = kInv4Pi;
    return true;
  }
  float mapPdf = 0;
  const Vec2f uv = distribution_.sample(u, &mapPdf);
  return finishSample(uv, mapPdf, direction, L, pdfOut);
}

namespace {

// Environment::sampleMany of a map, eight at a time (the tail's spare lanes repeat its first
// u), in AVX-512, AVX2 and baseline clones (as the kernels, core/simd.h): the same bits. A chunk's
// groups go through each stage of the search together, with the next stage's reads prefetched
// for all of them, so that their cache misses overlap.
ILLUM_SIMD_INLINE void sampleMapBody(const Environment::MapTables& tables, const Vec2f* u, int n,
                                     EnvironmentSample* out) {
  constexpr int kGroups = 8;
  simd::MapSampleLanes s[kGroups];
  for (int chunk = 0; chunk < n; chunk += kGroups * simd::kWidth) {
    const int groups = std::min(kGroups, (n - chunk + simd::kWidth - 1) / simd::kWidth);
    for (int g = 0; g < groups; ++g) {
      const int start = chunk + g * simd::kWidth, m = std::min(simd::kWidth, n - start);
      simd::vf ux, uy;
      for (int k = 0; k < simd::kWidth; ++k) {
        const Vec2f& uk = u[start + (k < m ? k : 0)];
        ux[k] = uk.x;
        uy[k] = uk.y;
      }
      simd::sampleRowLanes(tables, ux, uy, &s[g]);
      simd::prefetchRowSearch(tables, s[g]);
    }
    for (int g = 0; g < groups; ++g) {
      simd::sampleInRowLanes(tables, &s[g]);
      for (int k = 0; k < simd::kWidth; ++k) __builtin_prefetch(tables.texels + s[g].texel[k]);
    }
    for (int g = 0; g < groups; ++g) {
      const int start = chunk + g * simd::kWidth, m = std::min(simd::kWidth, n - start);
      simd::vf d[3], L[3], pdf;
      simd::vi ok;
      simd::finishSampleLanes(tables, s[g], d, L, &pdf, &ok);
      for (int k = 0; k < m; ++k) {
        EnvironmentSample& e = out[start + k];
        e.u = u[start + k];
        e.ok = ok[k] != 0;
        e.direction = e.ok ? Vec3f(d[0][k], d[1][k], d[2][k]) : Vec3f(0.0f);
        e.radiance = e.ok ? Vec3f(L[0][k], L[1][k], L[2][k]) : Vec3f(0.0f);
        e.pdf = e.ok ? pdf[k] : 0.0f;
      }
    }
  }
}

__attribute__((target("avx2"))) void sampleMapAvx2(const Environment::MapTables& tables,
                                                   const Vec2f* u, int n, EnvironmentSample* out) {
  sampleMapBody(tables, u, n, out);
}
ILLUM_TARGET_AVX512 void sampleMapAvx512(const Environment::MapTables& tables, const Vec2f* u,
                                         int n, EnvironmentSample* out) {
  sampleMapBody(tables, u, n, out);
}

void sampleMapBaseline(const Environment::MapTables& tables, const Vec2f* u, int n,
                       EnvironmentSample* out) {
  sampleMapBody(tables, u, n, out);
}

// Environment::radianceMany of a map, in the same three clones: a chunk's map positions first,
// their texels and bins prefetched, then the lookups.
ILLUM_SIMD_INLINE void radianceMapBody(const Environment::MapTables& tables, const Vec3f* dirs,
                                       int n, Vec3f* radiance, float* pdf) {
  constexpr int kGroups = 8;
  simd::vf u[kGroups], v[kGroups];
  for (int chunk = 0; chunk < n; chunk += kGroups * simd::kWidth) {
    const int groups = std::min(kGroups, (n - chunk + simd::kWidth - 1) / simd::kWidth);
    for (int g = 0; g < groups; ++g) {
      const int start = chunk + g * simd::kWidth, m = std::min(simd::kWidth, n - start);
      simd::vf dx, dy, dz;
      for (int k = 0; k < simd::kWidth; ++k) {
        const Vec3f& dk = dirs[start + (k < m ? k : 0)];
        dx[k] = dk.x;
        dy[k] = dk.y;
        dz[k] = dk.z;
      }
      const simd::vf d[3] = {dx, dy, dz};
      simd::directionToUvLanes(tables, d, &u[g], &v[g]);
      simd::prefetchRadianceAt(tables, u[g], v[g]);
    }
    for (int g = 0; g < groups; ++g) {
      const int start = chunk + g * simd::kWidth, m = std::min(simd::kWidth, n - start);
      simd::vf L[3], p;
      simd::environmentRadianceAt(tables, u[g], v[g], L, &p);
      for (int k = 0; k < m; ++k) {
        radiance[start + k] = Vec3f(L[0][k], L[1][k], L[2][k]);
        pdf[start + k] = p[k];
      }
    }
  }
}

__attribute__((target("avx2"))) void radianceMapAvx2(const Environment::MapTables& tables,
                                                     const Vec3f* dirs, int n, Vec3f* radiance,
                                                     float* pdf) {
  radianceMapBody(tables, dirs, n, radiance, pdf);
}
ILLUM_TARGET_AVX512 void radianceMapAvx512(const Environment::MapTables& tables, const Vec3f* dirs,
                                           int n, Vec3f* radiance, float* pdf) {
  radianceMapBody(tables, dirs, n, radiance, pdf);
}

void radianceMapBaseline(const Environment::MapTables& tables, const Vec3f* dirs, int n,
                         Vec3f* radiance, float* pdf) {
  radianceMapBody(tables, dirs, n, radiance, pdf);
}

}  // namespace

void Environment::radianceMany(const Vec3f* directions, int n, Vec3f* L, float* pdf) const {
  if (!active_ || texels_.empty()) {
    for (int k = 0; k < n; ++k) L[k] = radiance(directions[k], &pdf[k]);
    return;
  }
  simd::kernelClone(radianceMapAvx512, radianceMapAvx2, radianceMapBaseline)(mapTables(),
                                                                             directions, n, L, pdf);
}

void Environment::sampleMany(const Vec2f* u, int n, EnvironmentSample* out) const {
  if (!active_ || texels_.empty()) {
    for (int k = 0; k < n; ++k) {
      out[k].u = u[k];
      out[k].ok = sample(u[k], &out[k].direction, &out[k].radiance, &out[k].pdf);
    }
    return;
  }
  const MapTables tables = mapTables();
  simd::kernelClone(sampleMapAvx512, sampleMapAvx2, sampleMapBaseline)(tables, u, n, out);
}

bool Environment::finishSample(Vec2f uv, float mapPdf, Vec3f* direction, Vec3f* L,
                               float* pdfOut) const {
  // The radiance of the texel that was sampled (the pdf is that texel's), not of the texel the
  // direction maps back to, which at a texel's edge can be its neighbour after rounding. Read
  // first: it is usually a cache miss, which the trigonometry below then overlaps.
  const Vec3f radiance = texel(uv);
  float sinTheta, cosTheta;
  simd::sincos(uv.y * kPi, &sinTheta, &cosTheta);
  if (!(mapPdf > 0) || sinTheta <= 0) return false;
  *direction = uvToDirection(uv);
  *L = radiance;
  *pdfOut = mapPdf / (2 * kPi * kPi * sinTheta);
  return true;
}

}  // namespace illum
