// The SIMD helpers the shading kernels use (src/core/simd.h).
#include "core/simd.h"

#include <gtest/gtest.h>

#include <algorithm>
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

// The polynomial atan2 and acos are within a few 1e-7 of libm, including the axes, the
// diagonals, zero and signed zeros, and their one-value twins give the lanes' bits.
TEST(Simd, Atan2AndAcosMatchLibmAndTheirScalarTwins) {
  double worstAtan = 0, worstAcos = 0;
  for (int i = 0; i <= 100000; ++i) {
    const float angle = -3.2f + 6.4f * float(i) / 100000.0f;
    const float radius = 0.001f + float(i % 97);
    float y = radius * std::sin(angle), x = radius * std::cos(angle);
    if (i % 1000 == 0) x = 0;
    if (i % 1000 == 1) y = 0;
    if (i % 1000 == 2) y = x;
    const vf a = atan2(splat(y), splat(x));
    worstAtan = std::max(worstAtan, std::fabs(double(a[2]) - std::atan2(double(y), double(x))));
    ASSERT_EQ(atan2(y, x), a[0]) << y << " " << x;
    const float c = std::clamp(-1.0f + 2.0f * float(i) / 100000.0f, -1.0f, 1.0f);
    const vf ac = acos(splat(c));
    worstAcos = std::max(worstAcos, std::fabs(double(ac[6]) - std::acos(double(c))));
    ASSERT_EQ(acos(c), ac[0]) << c;
  }
  EXPECT_LT(worstAtan, 5e-7);
  EXPECT_LT(worstAcos, 5e-7);
  EXPECT_EQ(atan2(0.0f, 0.0f), 0.0f);
  EXPECT_EQ(acos(1.0f), 0.0f);
  EXPECT_NEAR(acos(-1.0f), 3.14159265358979f, 3e-7);
  EXPECT_NEAR(atan2(0.0f, -1.0f), 3.14159265358979f, 3e-7);
  EXPECT_NEAR(atan2(-1.0f, 0.0f), -1.57079632679490f, 2e-7);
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
