// The hit distance and barycentrics of triangle hits, recomputed from the ray and the triangle
// Embree reports (RayScene's queries): Embree's own values differ in their last bits between its
// kernels (single ray, packets, the SSE / AVX2 / AVX-512 builds it picks for the CPU), and every
// bit moves a path's next vertex, so a render would be reproducible only on one kind of CPU.
// Moller-Trumbore in single precision (as precise as Embree's own test), in lane-wise IEEE
// operations without FMA: the same bits on every machine, in the AVX2 and the baseline build.
#pragma once

#include <cstdint>

#include "core/math.h"

namespace illum {

// Up to kRefineLanes hits in structure-of-arrays form: ray origins and directions, the hit
// triangles' corners, and the results.
inline constexpr int kRefineLanes = 16;
struct TriangleHits {
  alignas(64) float ox[kRefineLanes], oy[kRefineLanes], oz[kRefineLanes];
  alignas(64) float dx[kRefineLanes], dy[kRefineLanes], dz[kRefineLanes];
  alignas(64) float p0x[kRefineLanes], p0y[kRefineLanes], p0z[kRefineLanes];
  alignas(64) float p1x[kRefineLanes], p1y[kRefineLanes], p1z[kRefineLanes];
  alignas(64) float p2x[kRefineLanes], p2y[kRefineLanes], p2z[kRefineLanes];
  // Outputs: t >= 0, u, v >= 0, u + v <= 1 (Embree's watertight test may accept a hit a
  // rounding error outside the triangle); ok[i] = 0 where the recomputation is degenerate (a
  // ray in the triangle's plane), whose hit then keeps Embree's values.
  alignas(64) float t[kRefineLanes], u[kRefineLanes], v[kRefineLanes];
  alignas(64) int32_t ok[kRefineLanes];

  void setCorners(int i, const Vec3f& a, const Vec3f& b, const Vec3f& c) {
    p0x[i] = a.x, p0y[i] = a.y, p0z[i] = a.z;
    p1x[i] = b.x, p1y[i] = b.y, p1z[i] = b.z;
    p2x[i] = c.x, p2y[i] = c.y, p2z[i] = c.z;
  }
  void setRay(int i, const Vec3f& o, const Vec3f& d) {
    ox[i] = o.x, oy[i] = o.y, oz[i] = o.z;
    dx[i] = d.x, dy[i] = d.y, dz[i] = d.z;
  }
};

// Refines lanes [0, n) of `h` (n <= kRefineLanes). The lanes up to the next multiple of the
// vector width are overwritten with copies of lane n - 1 and their results are to be ignored.
void refineTriangleHits(TriangleHits& h, int n);

// The same for one sphere hit (the root nearest Embree's t, in double precision).
void refineSphereHit(const Vec3f& o, const Vec3f& d, const float* sphere, float& t);

}  // namespace illum
