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

// Two unit squares in the plane y = 0 (the "matte", and a coplanar opaque square over x in
// [0, 1]) and a square at y = -1, two triangles each, in the order `order` gives: triangle t
// is triangle order[t] of the list matte 0, matte 1, coplanar 0, coplanar 1, lower 0, lower 1.
enum Square { kMatte, kCoplanar, kLower };
struct Planes {
  std::vector<Vec3f> positions;
  std::vector<uint32_t> indices;
  std::vector<Square> squareOf;  // by triangle
  std::vector<uint8_t> hidden;   // the matte's triangles
  explicit Planes(const std::vector<int>& order) {
    const float x0[3] = {-1, 0, -1}, x1[3] = {1, 1, 1}, y[3] = {0, 0, -1};
    for (int s = 0; s < 3; ++s)
      positions.insert(positions.end(), {Vec3f(x0[s], y[s], -1), Vec3f(x1[s], y[s], -1),
                                         Vec3f(x1[s], y[s], 1), Vec3f(x0[s], y[s], 1)});
    for (int t : order) {
      const uint32_t b = uint32_t(4 * (t / 2));
      if (t % 2 == 0)
        indices.insert(indices.end(), {b, b + 1, b + 2});
      else
        indices.insert(indices.end(), {b, b + 2, b + 3});
      squareOf.push_back(Square(t / 2));
      hidden.push_back(t / 2 == kMatte);
    }
    positions.reserve(positions.size() + 1);  // spare capacity: Embree shares the buffer
  }
};

TEST(RayScene, HiddenTrianglesArePassedOnlyByRaysThatSkipThem) {
  // The matte's triangles first, last (one run: shared index ranges) and apart (two runs: the
  // index arrays copied), with the positions shared or copied, at every packet width.
  const std::vector<std::vector<int>> orders = {
      {0, 1, 2, 3, 4, 5}, {2, 3, 4, 5, 0, 1}, {2, 0, 3, 4, 5, 1}, {2, 3, 0, 1, 4, 5}};
  for (const std::vector<int>& order : orders)
    for (const bool spare : {true, false})
      for (const int width : {1, 4, 8, 16}) {
        SCOPED_TRACE(::testing::Message()
                     << "order " << order[0] << order[1] << order[2] << order[3] << order[4]
                     << order[5] << ", shared " << spare << ", packet width " << width);
        Planes p(order);
        if (!spare) p.positions.shrink_to_fit();
        RayScene scene;
        scene.setPacketWidth(width);
        const uint32_t g = scene.addTriangles(p.positions, p.indices, p.hidden);
        scene.commit(false);
        const Vec3f down(0, -1, 0), matteOnly(-0.5f, 1, 0.1f), coplanar(0.5f, 1, 0.1f);
        auto on = [&](const RayHit& h, Square s) {
          return h.status == RayHit::Status::Hit && h.geometry == g && h.primitive < 6 &&
                 p.squareOf[h.primitive] == s;
        };

        // Closest hits: a ray that sees everything stops at the matte, reported as the mesh's
        // triangle; one that skips hidden triangles goes on to the lower square, and still
        // stops at the square coplanar with the matte.
        RayHit hit;
        ASSERT_TRUE(scene.intersect(matteOnly, down, 3.0f, hit));
        EXPECT_TRUE(on(hit, kMatte)) << hit.geometry << " " << hit.primitive;
        EXPECT_NEAR(hit.t, 1.0f, 1e-5f);
        ASSERT_TRUE(scene.intersect(matteOnly, down, 3.0f, hit, kRaySkipsHidden));
        EXPECT_TRUE(on(hit, kLower)) << hit.geometry << " " << hit.primitive;
        EXPECT_NEAR(hit.t, 2.0f, 1e-5f);
        EXPECT_FALSE(scene.intersect(matteOnly, down, 1.5f, hit, kRaySkipsHidden));
        ASSERT_TRUE(scene.intersect(coplanar, down, 3.0f, hit, kRaySkipsHidden));
        EXPECT_TRUE(on(hit, kCoplanar)) << hit.geometry << " " << hit.primitive;
        ASSERT_TRUE(scene.intersect(Vec3f(0.5f, -0.5f, 0.1f), down, 3.0f, hit));
        EXPECT_TRUE(on(hit, kLower)) << hit.geometry << " " << hit.primitive;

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
        RayArrays rays{ox.data(), oy.data(), oz.data(),  dx.data(),
                       dy.data(), dz.data(), tMax.data()};
        rays.mask = masks.data();
        const uint32_t ids[3] = {0, 1, 2};
        RayHit hits[3];
        scene.intersect(rays, ids, 3, hits, false);
        EXPECT_TRUE(on(hits[0], kMatte)) << hits[0].geometry << " " << hits[0].primitive;
        EXPECT_TRUE(on(hits[1], kLower)) << hits[1].geometry << " " << hits[1].primitive;
        EXPECT_TRUE(on(hits[2], kCoplanar)) << hits[2].geometry << " " << hits[2].primitive;
        tMax = {1.5f, 1.5f, 1.5f};
        uint8_t blocked[3] = {9, 9, 9};
        scene.occluded(rays, ids, 3, blocked);
        EXPECT_EQ(blocked[0], 0);  // (occlusion ignores the rays' own masks)
        EXPECT_EQ(blocked[1], 0);
        EXPECT_EQ(blocked[2], 1);
        scene.setOcclusionMask(kRaySeesEverything);
        scene.occluded(rays, ids, 3, blocked);
        EXPECT_EQ(blocked[0], 1);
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
