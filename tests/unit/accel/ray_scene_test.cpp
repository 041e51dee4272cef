// RayScene::skipInOcclusion: shadow rays pass the skipped triangles (illum 10 mattes) and only
// those; a surface coplanar with a skipped one still blocks (a walk through surfaces by closest
// hits let light through the shader ball's base there, which lies on the matte ground).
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

TEST(RayScene, OcclusionSkipsOnlyTheSkippedTriangles) {
  Planes p;
  RayScene scene;
  std::vector<uint8_t> skip(6, 0);
  skip[0] = skip[1] = 1;
  const uint32_t g = scene.addTriangles(p.positions, p.indices);
  scene.skipInOcclusion(g, skip.data());
  scene.commit(false);
  const Vec3f down(0, -1, 0);
  // Through the matte alone, stopping above the lower square: unblocked.
  EXPECT_FALSE(scene.occluded(Vec3f(-0.5f, 1, 0.1f), down, 1.5f));
  // Through the matte and the coplanar opaque square: blocked.
  EXPECT_TRUE(scene.occluded(Vec3f(0.5f, 1, 0.1f), down, 1.5f));
  // Through the matte down to the lower square: blocked by that.
  EXPECT_TRUE(scene.occluded(Vec3f(-0.5f, 1, 0.1f), down, 3.0f));
  // Closest hits are not filtered: the matte is still seen by camera and bounce rays.
  RayHit hit;
  ASSERT_TRUE(scene.intersect(Vec3f(-0.5f, 1, 0.1f), down, 3.0f, hit));
  EXPECT_NEAR(hit.t, 1.0f, 1e-5f);
  EXPECT_LT(hit.primitive, 2u);
  // The table is read at query time: a material edit that ends the matte blocks again.
  skip[0] = skip[1] = 0;
  EXPECT_TRUE(scene.occluded(Vec3f(-0.5f, 1, 0.1f), down, 1.5f));
  // Batched queries use the same filter.
  skip[0] = skip[1] = 1;
  RayArrays rays;
  std::vector<float> ox{-0.5f, 0.5f}, oy{1, 1}, oz{0.1f, 0.1f}, dx{0, 0}, dy{-1, -1}, dz{0, 0},
      tMax{1.5f, 1.5f};
  rays = {ox.data(), oy.data(), oz.data(), dx.data(), dy.data(), dz.data(), tMax.data()};
  const uint32_t ids[2] = {0, 1};
  uint8_t blocked[2] = {9, 9};
  scene.occluded(rays, ids, 2, blocked);
  EXPECT_EQ(blocked[0], 0);
  EXPECT_EQ(blocked[1], 1);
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
