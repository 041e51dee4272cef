// RayScene's batched queries in every packet width give the hits and occlusions of one ray at a
// time, for partial packets, shuffled ids and rays Embree would reject. Packets wider than the
// CPU's native width go through Embree's stream filter, which ignores the valid mask and traces
// every lane with tnear <= tfar: lanes left unfilled held whatever the stack held, and Embree
// aborted on them (every render on an AVX2 machine without AVX-512, before the fix).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "accel/ray_scene.h"

namespace illum {
namespace {

// Leaves NaN bytes (0xff) where the next calls' frames will be, as an earlier deep call would.
[[gnu::noinline]] void poisonStack() {
  volatile unsigned char junk[256 * 1024];
  std::memset(const_cast<unsigned char*>(junk), 0xff, sizeof junk);
}

struct RandomScene {
  std::vector<Vec3f> positions;
  std::vector<uint32_t> indices;
  RandomScene() {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1, 1);
    for (int t = 0; t < 200; ++t) {
      const Vec3f c(u(rng), u(rng), u(rng));
      for (int k = 0; k < 3; ++k) {
        indices.push_back(uint32_t(positions.size()));
        positions.push_back(c + Vec3f(u(rng), u(rng), u(rng)) * 0.3f);
      }
    }
    positions.reserve(positions.size() + 1);  // spare capacity: Embree shares the buffer
  }
};

struct Rays {
  std::vector<float> ox, oy, oz, dx, dy, dz, tMax;
  RayArrays arrays() {
    return {ox.data(), oy.data(), oz.data(), dx.data(), dy.data(), dz.data(), tMax.data()};
  }
  Vec3f origin(size_t i) const { return {ox[i], oy[i], oz[i]}; }
  Vec3f direction(size_t i) const { return {dx[i], dy[i], dz[i]}; }
};

// Rays from a sphere around the scene towards it, five in every 13 untraceable (NaN or infinite
// direction, an origin beyond Embree's limit, a negative or NaN tMax), some short enough to stop
// before it.
Rays randomRays(size_t n) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1, 1);
  Rays r;
  for (size_t i = 0; i < n; ++i) {
    Vec3f o(u(rng), u(rng), u(rng));
    o = normalize(o) * 3.0f;
    Vec3f d = normalize(Vec3f(u(rng), u(rng), u(rng)) * 0.5f - o);
    float tMax = i % 5 == 0 ? 2.0f : INFINITY;
    if (i % 13 == 3) d.x = NAN;
    if (i % 13 == 7) o.y = 1e30f;
    if (i % 13 == 11) tMax = -1;
    if (i % 13 == 5) d.z = -INFINITY;
    if (i % 13 == 9) tMax = NAN;
    r.ox.push_back(o.x), r.oy.push_back(o.y), r.oz.push_back(o.z);
    r.dx.push_back(d.x), r.dy.push_back(d.y), r.dz.push_back(d.z);
    r.tMax.push_back(tMax);
  }
  return r;
}

TEST(RayPackets, EveryWidthGivesTheHitsOfSingleRays) {
  RandomScene s;
  RayScene scene;
  scene.addTriangles(s.positions, s.indices);
  scene.commit(true);
  const int native = scene.nativePacketWidth();
  // (16 only from Embree's AVX-512 kernels, which RayScene leaves out: docs/DESIGN.md §7.)
  EXPECT_TRUE(native == 4 || native == 8) << native;
  EXPECT_EQ(scene.packetWidth(), native);

  const size_t n = 1000;
  Rays rays = randomRays(n);
  // Single-ray answers.
  std::vector<RayHit> expected(n);
  std::vector<uint8_t> expectedBlocked(n);
  size_t hits = 0, untraceable = 0;
  for (size_t i = 0; i < n; ++i) {
    const Vec3f o = rays.origin(i), d = rays.direction(i);
    if (!rayIsTraceable(o, d, rays.tMax[i])) {
      expected[i].status = RayHit::Status::Untraceable;
      expectedBlocked[i] = 1;
      ++untraceable;
      continue;
    }
    if (!scene.intersect(o, d, rays.tMax[i], expected[i]))
      expected[i].status = RayHit::Status::Miss;
    hits += expected[i].status == RayHit::Status::Hit;
    expectedBlocked[i] = scene.occluded(o, d, rays.tMax[i]);
  }
  ASSERT_GT(hits, n / 4);
  ASSERT_LT(hits, n - untraceable);  // some misses too
  ASSERT_GT(untraceable, 50u);

  std::vector<uint32_t> ids(n);
  for (size_t i = 0; i < n; ++i) ids[i] = uint32_t(i);
  std::shuffle(ids.begin(), ids.end(), std::mt19937(3));
  for (int width : {1, 4, 8, 16}) {
    scene.setPacketWidth(width);
    // Counts that leave every kind of partial packet, from one ray to all of them.
    for (int count : {1, 3, 9, 17, 100, int(n)}) {
      for (bool coherent : {false, true}) {
        SCOPED_TRACE(testing::Message() << "width " << width << ", " << count << " rays");
        std::vector<RayHit> got(n);
        std::vector<uint8_t> blocked(n, 7);
        poisonStack();
        scene.intersect(rays.arrays(), ids.data(), count, got.data(), coherent);
        poisonStack();
        scene.occluded(rays.arrays(), ids.data(), count, blocked.data());
        for (int k = 0; k < count; ++k) {
          const uint32_t i = ids[size_t(k)];
          ASSERT_EQ(got[i].status, expected[i].status) << "ray " << i;
          EXPECT_EQ(blocked[i], expectedBlocked[i]) << "ray " << i;
          if (expected[i].status != RayHit::Status::Hit) continue;
          EXPECT_EQ(got[i].primitive, expected[i].primitive) << "ray " << i;
          // The same bits: t, u and v are recomputed from the primitive (refineHit).
          EXPECT_EQ(got[i].t, expected[i].t) << "ray " << i;
          EXPECT_EQ(got[i].u, expected[i].u) << "ray " << i;
          EXPECT_EQ(got[i].v, expected[i].v) << "ray " << i;
        }
      }
    }
  }
  EXPECT_THROW(scene.setPacketWidth(12), std::invalid_argument);
}

// ILLUM_RAY_PACKET sets the default width; anything but 1, 4, 8 or 16 is an error naming it.
TEST(RayPackets, TheWidthVariableIsCheckedAndNamed) {
  setenv("ILLUM_RAY_PACKET", "4", 1);
  EXPECT_EQ(RayScene().packetWidth(), 4);
  for (const char* bad : {"abc", "12", "", "8x"}) {
    setenv("ILLUM_RAY_PACKET", bad, 1);
    try {
      RayScene scene;
      ADD_FAILURE() << "accepted ILLUM_RAY_PACKET=" << bad;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("ILLUM_RAY_PACKET"), std::string::npos) << e.what();
    }
  }
  unsetenv("ILLUM_RAY_PACKET");
  EXPECT_EQ(RayScene().packetWidth(), RayScene().nativePacketWidth());
}

}  // namespace
}  // namespace illum
