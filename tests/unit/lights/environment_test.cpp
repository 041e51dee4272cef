#include "lights/environment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <tuple>
#include <vector>

#include "core/hash.h"
#include "lights/environment_lanes.h"
#include "lights/light_set.h"

namespace illum {
namespace {

float unit(uint32_t a, uint32_t b) { return float(hashValues(a, b) >> 8) * 0x1p-24f; }

// A lat-long map with a bright patch, dark rows and black texels, rotated.
Environment testMap() {
  ImageRGBA image;
  image.width = 96;
  image.height = 40;
  image.pixels.assign(size_t(image.width) * size_t(image.height) * 4, 0.0f);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const uint32_t r = hashValues(uint32_t(x), uint32_t(y));
      const bool black = r % 5 == 0 || y % 9 == 4;
      const bool patch = x > 20 && x < 30 && y > 8 && y < 14;
      float* p = &image.pixels[(size_t(y) * size_t(image.width) + size_t(x)) * 4];
      for (int c = 0; c < 3; ++c)
        p[c] = black ? 0.0f : (patch ? 40.0f : 0.1f) * float(1 + (r >> (8 * c)) % 7);
      p[3] = 1;
    }
  return Environment::fromImage(image, false, 1.5f, 30.0f);
}

// Drawn together, the environment's samples are those drawn one by one; a light set given a
// sample drawn ahead for another u ignores it.
TEST(Environment, SamplesDrawnTogetherAreThoseDrawnOneByOne) {
  const Environment env = testMap();
  std::vector<Vec2f> us;
  for (uint32_t k = 0; k < 3000; ++k) us.push_back({unit(k, 3), unit(k, 4)});
  us.push_back({0.0f, 0.0f});
  us.push_back({0x1.fffffep-1f, 0x1.fffffep-1f});
  std::vector<EnvironmentSample> many(us.size());
  env.sampleMany(us.data(), int(us.size()), many.data());
  size_t ok = 0;
  for (size_t k = 0; k < us.size(); ++k) {
    Vec3f d(0.0f), L(0.0f);
    float pdf = -1;
    const bool one = env.sample(us[k], &d, &L, &pdf);
    ASSERT_EQ(many[k].ok, one) << k;
    EXPECT_EQ(many[k].u.x, us[k].x);
    EXPECT_EQ(many[k].u.y, us[k].y);
    if (!one) continue;
    ++ok;
    ASSERT_EQ(many[k].direction.x, d.x) << k;
    ASSERT_EQ(many[k].direction.y, d.y) << k;
    ASSERT_EQ(many[k].direction.z, d.z) << k;
    ASSERT_EQ(many[k].radiance.x, L.x) << k;
    ASSERT_EQ(many[k].radiance.z, L.z) << k;
    ASSERT_EQ(many[k].pdf, pdf) << k;
  }
  EXPECT_GT(ok, us.size() / 2);

  LightSetInputs in;
  in.environment = env;
  const LightSet lights(std::move(in));
  ASSERT_EQ(lights.size(), 1u);
  const Vec3f p(0.0f);
  for (size_t k = 0; k + 1 < us.size(); ++k) {
    LightSample plain, ahead, other;
    const bool a = lights.sample(p, 0.5f, us[k], plain);
    ASSERT_EQ(lights.sample(p, 0.5f, us[k], ahead, &many[k]), a);
    // A sample drawn for another u is not used.
    ASSERT_EQ(lights.sample(p, 0.5f, us[k], other, &many[k + 1]), a);
    if (!a) continue;
    EXPECT_EQ(ahead.wi.x, plain.wi.x);
    EXPECT_EQ(ahead.pdf, plain.pdf);
    EXPECT_EQ(ahead.Li.y, plain.Li.y);
    EXPECT_EQ(other.wi.y, plain.wi.y);
    EXPECT_EQ(other.pdf, plain.pdf);
  }
}

// testMap(), `other` rotated, and the smallest maps: one texel, a single row, a single column
// and an all-black map (sampled uniformly, as its distribution falls back to).
std::vector<Environment> testMaps(const ImageRGBA& other) {
  std::vector<Environment> maps{testMap(), Environment::fromImage(other, false, 1.0f, -75.0f)};
  for (const auto& [w, h, value] :
       {std::tuple{1, 1, 2.0f}, {5, 1, 1.0f}, {1, 4, 3.0f}, {6, 3, 0.0f}}) {
    ImageRGBA image(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        float* p = image.at(x, y);
        p[0] = p[1] = p[2] = value * float(1 + (x + 2 * y) % 3), p[3] = 1;
      }
    maps.push_back(Environment::fromImage(image, false, 1.0f, 10.0f));
  }
  return maps;
}

// The kernels' lane-parallel sampler (integrators/environment_lanes.h) gives sample()'s bits in
// every lane: directions, radiances, densities and which samples fail, for u at random, at 0
// and 1, and on the edges of guide intervals, for maps whose rows have empty runs and patches.
TEST(Environment, LanesSampleAsSampleDoes) {
  ImageRGBA sparse(37, 11);  // a width that is not a multiple of the guide's 4 bins
  for (int y = 0; y < sparse.height; ++y)
    for (int x = 0; x < sparse.width; ++x) {
      float* p = sparse.at(x, y);
      const float v = (x * 7 + y * 3) % 5 == 0 ? 0.0f : float(1 + (x * y) % 9);
      p[0] = v, p[1] = 0.5f * v, p[2] = x == 30 ? 300.0f : 0.0f, p[3] = 1;
    }
  for (const Environment& env : testMaps(sparse)) {
    std::vector<Vec2f> us;
    for (uint32_t k = 0; k < 4000; ++k) us.push_back({unit(k, 5), unit(k, 6)});
    for (int j = 0; j <= 64; ++j) {
      const float e = float(j) / 64;
      for (float x : {e, std::nextafter(e, 0.0f), std::nextafter(e, 1.0f)})
        us.push_back({std::clamp(x, 0.0f, 0x1.fffffep-1f), unit(uint32_t(j), 7)});
      us.push_back({unit(uint32_t(j), 8), std::min(e, 0x1.fffffep-1f)});
    }
    us.push_back({0.0f, 0.0f});
    us.push_back({0x1.fffffep-1f, 0x1.fffffep-1f});
    while (us.size() % simd::kWidth) us.push_back({0.5f, 0.5f});
    const Environment::MapTables tables = env.mapTables();
    for (size_t start = 0; start < us.size(); start += simd::kWidth) {
      simd::vf ux, uy;
      for (int k = 0; k < simd::kWidth; ++k) ux[k] = us[start + k].x, uy[k] = us[start + k].y;
      simd::vf d[3], L[3], pdf;
      simd::vi ok;
      simd::sampleEnvironmentLanes(tables, ux, uy, d, L, &pdf, &ok);
      for (int k = 0; k < simd::kWidth; ++k) {
        Vec3f dk(0.0f), Lk(0.0f);
        float pk = 0;
        const bool one = env.sample(us[start + k], &dk, &Lk, &pk);
        ASSERT_EQ(ok[k] != 0, one) << start + k;
        if (!one) continue;
        ASSERT_EQ(d[0][k], dk.x) << start + k;
        ASSERT_EQ(d[1][k], dk.y) << start + k;
        ASSERT_EQ(d[2][k], dk.z) << start + k;
        ASSERT_EQ(L[0][k], Lk.x) << start + k;
        ASSERT_EQ(L[1][k], Lk.y) << start + k;
        ASSERT_EQ(L[2][k], Lk.z) << start + k;
        ASSERT_EQ(pdf[k], pk) << start + k;
      }
    }
  }
}

// Looked up together (radianceMany, lane-parallel), directions get radiance()'s texel and
// pdf()'s density bit for bit: random directions, the poles, the seam behind the map's centre
// and the axes.
TEST(Environment, RadianceManyIsRadianceOneByOne) {
  for (const Environment& env : testMaps(ImageRGBA(5, 3))) {
    std::vector<Vec3f> dirs;
    for (uint32_t k = 0; k < 3000; ++k) {
      const float z = 1 - 2 * unit(k, 9), phi = 6.2831853f * unit(k, 10);
      const float r = std::sqrt(std::max(0.0f, 1 - z * z));
      dirs.push_back({r * std::cos(phi), z, r * std::sin(phi)});
    }
    for (const Vec3f& d : {Vec3f(0, 1, 0), Vec3f(0, -1, 0), Vec3f(1, 0, 0), Vec3f(-1, 0, 0),
                           Vec3f(0, 0, 1), Vec3f(0, 0, -1), Vec3f(1e-8f, 0.5f, 0.8f),
                           Vec3f(-1e-8f, 0.5f, 0.8f), Vec3f(0.0f, 0.6f, 0.8f)})
      dirs.push_back(normalize(d));
    std::vector<Vec3f> L(dirs.size());
    std::vector<float> pdf(dirs.size());
    env.radianceMany(dirs.data(), int(dirs.size()), L.data(), pdf.data());
    for (size_t k = 0; k < dirs.size(); ++k) {
      float p = -1;
      const Vec3f one = env.radiance(dirs[k], &p);
      ASSERT_EQ(L[k].x, one.x) << k;
      ASSERT_EQ(L[k].y, one.y) << k;
      ASSERT_EQ(L[k].z, one.z) << k;
      ASSERT_EQ(pdf[k], p) << k;
      ASSERT_EQ(p, env.pdf(dirs[k])) << k;
    }
  }
}

TEST(Environment, UnreadableMapSaysWhichFileOnce) {
  const std::filesystem::path missing =
      std::filesystem::temp_directory_path() / "illum-no-such-environment.exr";
  Environment e;
  const std::string error = Environment::fromMap(missing, 1.0f, 0.0f, e);
  EXPECT_FALSE(e.active());
  EXPECT_EQ(error, "environment map: cannot read " + missing.string() + ": no such file");
}

}  // namespace
}  // namespace illum
