// The SIMD helpers the shading kernels use (src/core/simd.h).
#include "core/simd.h"

#include <gtest/gtest.h>

#include <cmath>

namespace illum::simd {
namespace {

// The polynomial sincos is within a few 1e-7 of libm over the arguments sampling uses (the
// concentric disk's angles in [-pi/2, pi], 2 pi u for the sphere) and beyond.
TEST(Simd, SincosMatchesLibm) {
  double worst = 0;
  for (int i = 0; i <= 200000; ++i) {
    const float x = -7.0f + 14.0f * float(i) / 200000.0f;
    vf s, c;
    sincos(splat(x), &s, &c);
    worst = std::max(worst, std::fabs(double(s[3]) - std::sin(double(x))));
    worst = std::max(worst, std::fabs(double(c[5]) - std::cos(double(x))));
    ASSERT_LE(s[0] * s[0] + c[0] * c[0], 1.000001f) << x;
  }
  EXPECT_LT(worst, 6e-7);
}

// The one-value sincos gives the lanes' bits.
TEST(Simd, ScalarSincosIsTheLanesSincos) {
  for (int i = 0; i <= 100000; ++i) {
    const float x = -10.0f + 20.0f * float(i) / 100000.0f;
    vf s, c;
    sincos(splat(x), &s, &c);
    float s1 = 0, c1 = 0;
    sincos(x, &s1, &c1);
    ASSERT_EQ(s1, s[0]) << x;
    ASSERT_EQ(c1, c[0]) << x;
  }
}

TEST(Simd, LanewiseOperations) {
  vf a{}, b{};
  for (int k = 0; k < kWidth; ++k) {
    a[k] = float(k) - 3.5f;
    b[k] = float(k * k) * 0.25f;
  }
  const vf m = min(a, b), M = max(a, b), r = sqrt(b), z = safeSqrt(a);
  const vf s = select(a > 0.0f, a, b);
  for (int k = 0; k < kWidth; ++k) {
    EXPECT_EQ(m[k], std::min(a[k], b[k]));
    EXPECT_EQ(M[k], std::max(a[k], b[k]));
    EXPECT_EQ(r[k], std::sqrt(b[k]));  // correctly rounded, as the scalar code
    EXPECT_EQ(z[k], a[k] > 0 ? std::sqrt(a[k]) : 0.0f);
    EXPECT_EQ(s[k], a[k] > 0 ? a[k] : b[k]);
    EXPECT_EQ(abs(a)[k], std::fabs(a[k]));
  }
  EXPECT_TRUE(anyTrue(a > 0.0f));
  EXPECT_FALSE(anyTrue(a > 100.0f));
}

}  // namespace
}  // namespace illum::simd
