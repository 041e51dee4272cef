// refineTriangleHits: the recomputed hit is on the ray and on the triangle, whatever the lane
// count; degenerate hits are flagged and keep Embree's values.
#include "accel/hit_refinement.h"

#include <gtest/gtest.h>

#include <random>

namespace illum {
namespace {

TEST(HitRefinement, RecomputedHitsLieOnTheRayAndTheTriangle) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u01(0, 1), u(-1, 1);
  for (int n = 1; n <= kRefineLanes; ++n) {
    TriangleHits h;
    float expectU[kRefineLanes], expectV[kRefineLanes], expectT[kRefineLanes];
    for (int i = 0; i < n; ++i) {
      const Vec3f a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng));
      float bu = u01(rng), bv = u01(rng);
      if (bu + bv > 1) bu = 1 - bu, bv = 1 - bv;
      const Vec3f p = a * (1 - bu - bv) + b * bu + c * bv;
      const Vec3f o = Vec3f(u(rng), u(rng), u(rng)) * 4.0f;
      const float dist = length(p - o);
      h.setRay(i, o, (p - o) / dist);
      h.setCorners(i, a, b, c);
      expectU[i] = bu, expectV[i] = bv, expectT[i] = dist;
    }
    refineTriangleHits(h, n);
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(h.ok[i]) << n << " lanes, lane " << i;
      EXPECT_NEAR(h.u[i], expectU[i], 2e-4f) << n << " lanes, lane " << i;
      EXPECT_NEAR(h.v[i], expectV[i], 2e-4f) << n << " lanes, lane " << i;
      EXPECT_NEAR(h.t[i], expectT[i], 2e-4f * expectT[i]) << n << " lanes, lane " << i;
      EXPECT_GE(h.u[i], 0.0f);
      EXPECT_GE(h.v[i], 0.0f);
      EXPECT_LE(h.u[i] + h.v[i], 1.0f + 1e-6f);
    }
  }
}

TEST(HitRefinement, ClampsToTheTriangleAndFlagsDegenerateHits) {
  TriangleHits h;
  // Lane 0: a ray through a point just outside the edge u + v = 1 comes back onto it.
  h.setCorners(0, Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(0, 1, 0));
  h.setRay(0, Vec3f(0.6f, 0.41f, 1), Vec3f(0, 0, -1));
  // Lane 1: a ray in the triangle's plane.
  h.setCorners(1, Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(0, 1, 0));
  h.setRay(1, Vec3f(-1, 0.2f, 0), Vec3f(1, 0, 0));
  // Lane 2: behind the origin (t < 0) is clamped to 0.
  h.setCorners(2, Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(0, 1, 0));
  h.setRay(2, Vec3f(0.2f, 0.2f, -1e-3f), Vec3f(0, 0, -1));
  refineTriangleHits(h, 3);
  ASSERT_TRUE(h.ok[0]);
  EXPECT_LE(h.u[0] + h.v[0], 1.0f);
  EXPECT_NEAR(h.u[0] + h.v[0], 1.0f, 1e-6f);
  EXPECT_NEAR(h.u[0] / h.v[0], 0.6f / 0.41f, 1e-4f);
  EXPECT_NEAR(h.t[0], 1.0f, 1e-6f);
  EXPECT_FALSE(h.ok[1]);
  ASSERT_TRUE(h.ok[2]);
  EXPECT_EQ(h.t[2], 0.0f);
}

TEST(HitRefinement, SphereHitsTakeTheRootEmbreeFound) {
  const float sphere[4] = {0, 0, 0, 1};
  float t = 2.0001f;  // from outside: the near root, 2
  refineSphereHit(Vec3f(0, 0, 3), Vec3f(0, 0, -1), sphere, t);
  EXPECT_EQ(t, 2.0f);
  t = 0.9999f;  // from inside: the far root, 1
  refineSphereHit(Vec3f(0, 0, 0), Vec3f(0, 0, -1), sphere, t);
  EXPECT_EQ(t, 1.0f);
  t = 5;  // a miss of the quadratic (grazing): unchanged
  refineSphereHit(Vec3f(0, 2, 3), Vec3f(0, 0, -1), sphere, t);
  EXPECT_EQ(t, 5.0f);
}

}  // namespace
}  // namespace illum
