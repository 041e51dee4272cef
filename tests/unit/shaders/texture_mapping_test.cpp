// Option maths of obj-mtl-spec.md §2.7/§2.8 (shaders/mtl/texture_mapping.h).
#include "mtl/texture_mapping.h"

#include <gtest/gtest.h>

#include <random>

namespace illum::mtl {
namespace {

TEST(TextureMapping, ScaleOffsetIsSUvPlusO) {
  Vec3f r = scaleOffset({0.25f, 0.5f, 0.0f}, {2, 3, 1}, {0.5f, -0.25f, 0.125f});
  EXPECT_FLOAT_EQ(r.x, 1.0f);
  EXPECT_FLOAT_EQ(r.y, 1.25f);
  EXPECT_FLOAT_EQ(r.z, 0.125f);
}

TEST(TextureMapping, ZeroTurbulenceIsExactlyIdentity) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> U(-10.0f, 10.0f);
  for (int i = 0; i < 1000; ++i) {
    Vec3f uv(U(rng), U(rng), U(rng)), P(U(rng), U(rng), U(rng));
    Vec3f a = mapTexcoord(uv, {1.5f, 0.5f, 1}, {0.1f, 0.2f, 0}, Vec3f(0.0f), P);
    Vec3f b = scaleOffset(uv, {1.5f, 0.5f, 1}, {0.1f, 0.2f, 0});
    EXPECT_EQ(a, b);
  }
}

TEST(TextureMapping, TurbulenceMovesLookupsWithZeroMean) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> U(-50.0f, 50.0f);
  const int n = 40000;
  double sum[3] = {0, 0, 0}, sumAbs[3] = {0, 0, 0};
  const Vec3f t(0.2f, 0.1f, 0.05f);
  for (int i = 0; i < n; ++i) {
    Vec3f P(U(rng), U(rng), U(rng));
    Vec3f uv(0.5f, 0.5f, 0.0f);
    Vec3f d = mapTexcoord(uv, Vec3f(1.0f), Vec3f(0.0f), t, P) - uv;
    for (int c = 0; c < 3; ++c) {
      sum[c] += d[c] / t[c];
      sumAbs[c] += std::fabs(d[c] / t[c]);
      EXPECT_LE(std::fabs(d[c]), t[c] * 1.01f);
    }
  }
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(sum[c] / n, 0.0, 0.01) << "channel " << c;  // zero mean
    EXPECT_GT(sumAbs[c] / n, 0.05) << "channel " << c;      // it does move lookups
  }
}

TEST(TextureMapping, TurbulenceChannelsAreIndependentAndContinuous) {
  // Different channels give different values at the same point.
  int differ = 0;
  for (int i = 0; i < 100; ++i) {
    Vec3f P(0.37f * i, 0.11f * i + 0.3f, 0.05f * i + 0.7f);
    Vec3f t = turbulence(P);
    if (std::fabs(t.x - t.y) > 1e-3f && std::fabs(t.y - t.z) > 1e-3f) ++differ;
    // Continuity: a tiny step changes the value only a little.
    Vec3f t2 = turbulence(P + Vec3f(1e-4f));
    EXPECT_NEAR(t.x, t2.x, 1e-2f);
  }
  EXPECT_GT(differ, 90);
  // Gradient noise vanishes at lattice points.
  EXPECT_EQ(perlinNoise({3, -2, 5}), 0.0f);
}

TEST(TextureMapping, ClampRegion) {
  EXPECT_TRUE(insideClampRegion({0.0f, 1.0f, 7.0f}));
  EXPECT_TRUE(insideClampRegion({0.5f, 0.5f, 0.0f}));
  EXPECT_FALSE(insideClampRegion({1.01f, 0.5f, 0.0f}));
  EXPECT_FALSE(insideClampRegion({0.5f, -0.01f, 0.0f}));
  // -s 2 2 -clamp on: only the lower-left quarter of the surface keeps the map.
  EXPECT_TRUE(insideClampRegion(scaleOffset({0.4f, 0.4f, 0}, {2, 2, 1}, Vec3f(0.0f))));
  EXPECT_FALSE(insideClampRegion(scaleOffset({0.6f, 0.4f, 0}, {2, 2, 1}, Vec3f(0.0f))));
}

TEST(TextureMapping, MmIsBasePlusGainTimesValue) {
  EXPECT_FLOAT_EQ(remapValue(0.0f, 0.2f, 0.8f), 0.2f);
  EXPECT_FLOAT_EQ(remapValue(1.0f, 0.2f, 0.8f), 1.0f);
  EXPECT_FLOAT_EQ(remapValue(0.5f, 0.0f, 1.0f), 0.5f);
  Vec3f v = remapValue(Vec3f(0.5f, 0.0f, 1.0f), 0.1f, 2.0f);
  EXPECT_FLOAT_EQ(v.x, 1.1f);
  EXPECT_FLOAT_EQ(v.y, 0.1f);
  EXPECT_FLOAT_EQ(v.z, 2.1f);
}

TEST(TextureMapping, DecalBlendIsExactAndClamped) {
  Vec3f map(1.0f, 0.0f, 0.5f), K(0.0f, 1.0f, 0.25f);
  Vec3f half = decalBlend(map, K, 0.5f);
  EXPECT_FLOAT_EQ(half.x, 0.5f);
  EXPECT_FLOAT_EQ(half.y, 0.5f);
  EXPECT_FLOAT_EQ(half.z, 0.375f);
  EXPECT_EQ(decalBlend(map, K, 0.0f), K);
  EXPECT_EQ(decalBlend(map, K, 1.0f), map);
  EXPECT_EQ(decalBlend(map, K, 2.0f), map);  // δ clamped to [0,1]
  EXPECT_EQ(decalBlend(map, K, -1.0f), K);
}

TEST(TextureMapping, DefaultImfchanPerSlot) {
  EXPECT_EQ(defaultImfchan(TextureRole::Scalar), 'l');
  EXPECT_EQ(defaultImfchan(TextureRole::Bump), 'l');
  EXPECT_EQ(defaultImfchan(TextureRole::Decal), 'm');
  EXPECT_EQ(defaultImfchan(TextureRole::Color), 0);
  EXPECT_TRUE(isColorRole(TextureRole::Reflection));
  EXPECT_FALSE(isColorRole(TextureRole::Normal));
}

TEST(TextureMapping, ImageTFlipsV) {
  Vec2f st = uvToImageST(0.25f, 0.25f);
  EXPECT_FLOAT_EQ(st.x, 0.25f);
  EXPECT_FLOAT_EQ(st.y, 0.75f);
}

}  // namespace
}  // namespace illum::mtl
