// RayScene's hidden triangles (illum 10 mattes): rays of mask kRaySkipsHidden, and occlusion
// queries under that mask, pass them and only them; a surface coplanar with a hidden one still
// stops them (a walk through surfaces by closest hits let light through the shader ball's base
// there, which lay on the matte ground); a hit on them is reported as the mesh's own triangle.
#include "accel/ray_scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace illum {
namespace {

// Two unit squares in the plane y = 0 (triangles 0-1: the "matte", 2-3: a coplanar opaque
// square over x in [0, 1]) and a square at y = -1 (triangles 4-5).
struct Planes {
  std::vector<Vec3f> positions;
  std::vector<uint32_t> indices;
  Planes() {
    auto square = [&](float x0, float x1, float y) {
      const uint32_t b = uint32_t(positions.size());
      positions.insert(positions.end(),
                       {Vec3f(x0, y, -1), Vec3f(x1, y, -1), Vec3f(x1, y, 1), Vec3f(x0, y, 1)});
      indices.insert(indices.end(), {b, b + 1, b + 2, b, b + 2, b + 3});
    };
    square(-1, 1, 0);
    square(0, 1, 0);
    square(-1, 1, -1);
    positions.reserve(positions.size() + 1);  // spare capacity: Embree shares the buffer
  }
};

TEST(RayScene, HiddenTrianglesArePassedOnlyByRaysThatSkipThem) {
  for (const bool spare : {true, false})  // positions shared with Embree, or copied
    for (const int width : {1, 4, 8, 16}) {
      SCOPED_TRACE(::testing::Message() << "shared " << spare << ", packet width " << width);
      Planes p;
      if (!spare) p.positions.shrink_to_fit();
      RayScene scene;
      scene.setPacketWidth(width);
      const std::vector<uint8_t> hidden{1, 1, 0, 0, 0, 0};
      const uint32_t g = scene.addTriangles(p.positions, p.indices, hidden);
      scene.commit(false);
      const Vec3f down(0, -1, 0), matteOnly(-0.5f, 1, 0.1f), coplanar(0.5f, 1, 0.1f);

      // Closest hits: a ray that sees everything stops at the matte, reported as the mesh's
      // triangle 0 or 1; one that skips hidden triangles goes on to the lower square, and
      // still stops at the square coplanar with the matte.
      RayHit hit;
      ASSERT_TRUE(scene.intersect(matteOnly, down, 3.0f, hit));
      EXPECT_EQ(hit.geometry, g);
      EXPECT_LT(hit.primitive, 2u);
      EXPECT_NEAR(hit.t, 1.0f, 1e-5f);
      ASSERT_TRUE(scene.intersect(matteOnly, down, 3.0f, hit, kRaySkipsHidden));
      EXPECT_EQ(hit.geometry, g);
      EXPECT_GE(hit.primitive, 4u);
      EXPECT_NEAR(hit.t, 2.0f, 1e-5f);
      EXPECT_FALSE(scene.intersect(matteOnly, down, 1.5f, hit, kRaySkipsHidden));
      ASSERT_TRUE(scene.intersect(coplanar, down, 3.0f, hit, kRaySkipsHidden));
      EXPECT_TRUE(hit.primitive == 2 || hit.primitive == 3) << hit.primitive;

      // Occlusion: every ray is blocked by the matte until the mask skips it.
      EXPECT_TRUE(scene.occluded(matteOnly, down, 1.5f));
      scene.setOcclusionMask(kRaySkipsHidden);
      EXPECT_FALSE(scene.occluded(matteOnly, down, 1.5f));  // the matte alone
      EXPECT_TRUE(scene.occluded(coplanar, down, 1.5f));    // and the coplanar square
      EXPECT_TRUE(scene.occluded(matteOnly, down, 3.0f));   // down to the lower square

      // Batched queries: each ray's own mask for hits, the occlusion mask for shadow rays.
      std::vector<float> ox{-0.5f, -0.5f, 0.5f}, oy{1, 1, 1}, oz{0.1f, 0.1f, 0.1f}, dx{0, 0, 0},
          dy{-1, -1, -1}, dz{0, 0, 0}, tMax{3, 3, 1.5f};
      const std::vector<uint32_t> masks{kRaySeesEverything, kRaySkipsHidden, kRaySkipsHidden};
      RayArrays rays{ox.data(), oy.data(), oz.data(), dx.data(), dy.data(), dz.data(), tMax.data()};
      rays.mask = masks.data();
      const uint32_t ids[3] = {0, 1, 2};
      RayHit hits[3];
      scene.intersect(rays, ids, 3, hits, false);
      ASSERT_EQ(hits[0].status, RayHit::Status::Hit);
      EXPECT_EQ(hits[0].geometry, g);
      EXPECT_LT(hits[0].primitive, 2u);
      ASSERT_EQ(hits[1].status, RayHit::Status::Hit);
      EXPECT_GE(hits[1].primitive, 4u);
      ASSERT_EQ(hits[2].status, RayHit::Status::Hit);
      EXPECT_TRUE(hits[2].primitive == 2 || hits[2].primitive == 3) << hits[2].primitive;
      tMax = {1.5f, 1.5f, 1.5f};
      uint8_t blocked[3] = {9, 9, 9};
      scene.occluded(rays, ids, 3, blocked);
      EXPECT_EQ(blocked[0], 0);  // (occlusion ignores the rays' own masks)
      EXPECT_EQ(blocked[1], 0);
      EXPECT_EQ(blocked[2], 1);
      scene.setOcclusionMask(kRaySeesEverything);
      scene.occluded(rays, ids, 3, blocked);
      EXPECT_EQ(blocked[0], 1);

      // A bare Embree hit on the hidden geometry (the next id) as the queries report it.
      RayHit bare;
      bare.status = RayHit::Status::Hit;
      bare.geometry = g + 1;
      bare.primitive = 1;
      const RayHit reported = scene.reported(bare);
      EXPECT_EQ(reported.geometry, g);
      EXPECT_EQ(reported.primitive, 1u);
    }
}

// Embree asserts on rays outside its range, so rayIsTraceable must refuse exactly those: any
// component beyond its limit of 1.844e18 (or NaN, or infinite), and a NaN or negative tMax.
TEST(RayScene, TraceableRaysAreThoseWithinEmbreesLimits) {
  const float limit = 1.844e18f, above = std::nextafter(limit, INFINITY);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Vec3f o(1.0f, -2.0f, 3.0f), d(0.0f, 0.0f, 1.0f);
  EXPECT_TRUE(rayIsTraceable(o, d, INFINITY));
  EXPECT_TRUE(rayIsTraceable(o, d, 0.0f));
  EXPECT_TRUE(rayIsTraceable(o, d, -0.0f));
  EXPECT_FALSE(rayIsTraceable(o, d, -1e-30f));
  EXPECT_FALSE(rayIsTraceable(o, d, nan));
  for (int axis = 0; axis < 6; ++axis)
    for (float bad : {above, -above, INFINITY, -INFINITY, nan, -nan}) {
      Vec3f oo = o, dd = d;
      (axis < 3 ? oo : dd)[axis % 3] = bad;
      EXPECT_FALSE(rayIsTraceable(oo, dd, INFINITY)) << "axis " << axis << " value " << bad;
      (axis < 3 ? oo : dd)[axis % 3] = axis % 2 ? -limit : limit;
      EXPECT_TRUE(rayIsTraceable(oo, dd, INFINITY)) << "axis " << axis << " at the limit";
    }
}

}  // namespace
}  // namespace illum
