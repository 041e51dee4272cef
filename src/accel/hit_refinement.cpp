#include "accel/hit_refinement.h"

#include <algorithm>
#include <cmath>

#include "core/simd.h"

namespace illum {

namespace {

using namespace simd;

ILLUM_SIMD_INLINE vf load(const float* p) {
  vf v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
ILLUM_SIMD_INLINE void store(float* p, vf v) { __builtin_memcpy(p, &v, sizeof v); }

ILLUM_SIMD_INLINE void refineBody(TriangleHits& h, int n) {
  static_assert(kRefineLanes % kWidth == 0);
  for (int s = 0; s < n; s += kWidth) {
    const vf ox = load(h.ox + s), oy = load(h.oy + s), oz = load(h.oz + s);
    const vf dx = load(h.dx + s), dy = load(h.dy + s), dz = load(h.dz + s);
    const vf ax = load(h.p0x + s), ay = load(h.p0y + s), az = load(h.p0z + s);
    const vf e1x = load(h.p1x + s) - ax, e1y = load(h.p1y + s) - ay, e1z = load(h.p1z + s) - az;
    const vf e2x = load(h.p2x + s) - ax, e2y = load(h.p2y + s) - ay, e2z = load(h.p2z + s) - az;
    // pv = d x e2, det = e1 . pv, tv = o - p0, qv = tv x e1.
    const vf pvx = dy * e2z - dz * e2y, pvy = dz * e2x - dx * e2z, pvz = dx * e2y - dy * e2x;
    const vf det = e1x * pvx + e1y * pvy + e1z * pvz;
    const vf inv = 1.0f / det;
    const vf tvx = ox - ax, tvy = oy - ay, tvz = oz - az;
    const vf qvx = tvy * e1z - tvz * e1y, qvy = tvz * e1x - tvx * e1z, qvz = tvx * e1y - tvy * e1x;
    vf u = (tvx * pvx + tvy * pvy + tvz * pvz) * inv;
    vf v = (dx * qvx + dy * qvy + dz * qvz) * inv;
    const vf t = (e2x * qvx + e2y * qvy + e2z * qvz) * inv;
    // Finite (NaN fails the compare) and not degenerate.
    constexpr float kMax = __FLT_MAX__;
    const vi ok = (abs(det) > 0.0f) & (abs(t) <= kMax) & (abs(u) <= kMax) & (abs(v) <= kMax);
    u = min(max(u, splat(0.0f)), splat(1.0f));
    v = min(max(v, splat(0.0f)), splat(1.0f));
    const vf sum = u + v;
    const vi over = sum > 1.0f;
    u = select(over, u / sum, u);
    v = select(over, v / sum, v);
    store(h.t + s, max(t, splat(0.0f)));
    store(h.u + s, u);
    store(h.v + s, v);
    __builtin_memcpy(h.ok + s, &ok, sizeof ok);
  }
}

__attribute__((target("avx2"))) void refineAvx2(TriangleHits& h, int n) { refineBody(h, n); }
ILLUM_TARGET_AVX512 void refineAvx512(TriangleHits& h, int n) { refineBody(h, n); }
void refineBaseline(TriangleHits& h, int n) { refineBody(h, n); }

}  // namespace

void refineTriangleHits(TriangleHits& h, int n) {
  if (n <= 0) return;
  // Lanes up to the next multiple of the vector width repeat the last hit, so that they hold
  // ordinary values rather than garbage or denormals.
  const int padded = std::min(kRefineLanes, (n + kWidth - 1) / kWidth * kWidth);
  if (padded > n)
    for (float* a : {h.ox, h.oy, h.oz, h.dx, h.dy, h.dz, h.p0x, h.p0y, h.p0z, h.p1x, h.p1y, h.p1z,
                     h.p2x, h.p2y, h.p2z})
      std::fill(a + n, a + padded, a[n - 1]);
  simd::kernelClone(refineAvx512, refineAvx2, refineBaseline)(h, n);
}

void refineSphereHit(const Vec3f& o, const Vec3f& d, const float* sphere, float& tHit) {
  const double ocx = double(o.x) - sphere[0], ocy = double(o.y) - sphere[1],
               ocz = double(o.z) - sphere[2];
  const double dx = d.x, dy = d.y, dz = d.z;
  const double a = dx * dx + dy * dy + dz * dz, b = ocx * dx + ocy * dy + ocz * dz,
               c = ocx * ocx + ocy * ocy + ocz * ocz - double(sphere[3]) * sphere[3];
  const double disc = b * b - a * c;
  if (!(disc >= 0) || !(a > 0)) return;  // grazing: Embree's t stays
  const double root = std::sqrt(disc);
  const double near = (-b - root) / a, far = (-b + root) / a;
  // The root Embree found (the nearer one unless the ray starts inside).
  const double t = std::fabs(near - tHit) <= std::fabs(far - tHit) ? near : far;
  if (std::isfinite(t)) tHit = std::max(0.0f, float(t));
}

}  // namespace illum
