// The SIMD kernel's GGX lobe and shading frame (integrators/diffuse_shading.h) against the
// scalar lobes the general path evaluates (shaders/common/microfacet.h,
// lobes/microfacet_reflection.h, core/math.h's Frame): the same values to rounding, lane by
// lane, over random directions and roughnesses, including grazing and below-surface ones.
#include <gtest/gtest.h>

#include <cmath>

#include "core/hash.h"
#include "integrators/diffuse_shading.h"
#include "lobes/microfacet_reflection.h"

namespace illum {
namespace {

using namespace diffuse;

float unit(uint32_t a, uint32_t b) { return float(hashValues(a, b) >> 8) * 0x1p-24f; }

Vec3f randomDirection(uint32_t a, uint32_t b) {
  const float z = 1 - 2 * unit(a, b), phi = 6.2831853f * unit(a, b + 1);
  const float r = std::sqrt(std::max(0.0f, 1 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

// |a - b| within a few ulps of the larger, or of `floor` (unit vectors' components: their
// rounding is relative to the vector's length, not to the component).
void expectClose(float a, float b, const char* what, int k, float floor = 1e-6f) {
  const float scale = std::max({std::fabs(a), std::fabs(b), floor});
  EXPECT_LE(std::fabs(a - b), 2e-5f * scale) << what << " lane " << k << ": " << a << " vs " << b;
}

TEST(KernelLobes, GgxAndFrameMatchTheScalarLobes) {
  int nonzero = 0;
  for (uint32_t round = 0; round < 400; ++round) {
    V3 n, woW, wiW, woL, wiL;
    vf alpha, u0, u1;
    Vec3f ns[kWidth], wo[kWidth], wi[kWidth];
    for (int k = 0; k < kWidth; ++k) {
      const uint32_t id = round * kWidth + uint32_t(k);
      ns[k] = randomDirection(id, 1);
      wo[k] = randomDirection(id, 3);
      wi[k] = randomDirection(id, 5);
      if (dot(wo[k], ns[k]) < 0) wo[k] = -wo[k];
      if (k % 2 == 0 && dot(wi[k], ns[k]) < 0) wi[k] = -wi[k];  // odd lanes: half below
      setLane(n, k, ns[k]);
      setLane(woW, k, wo[k]);
      setLane(wiW, k, wi[k]);
      alpha[k] = 0.01f + unit(id, 7);
      u0[k] = unit(id, 8);
      u1[k] = unit(id, 9);
    }
    const FrameLanes frame = frameOf(n);
    woL = toLocal(frame, woW);
    wiL = toLocal(frame, wiW);
    vf f, pdf;
    ggxEval(woL, wiL, alpha, &f, &pdf);
    const V3 wm = ggxSampleNormal(woL, alpha, u0, u1);
    const V3 back = toWorld(frame, wiL);
    for (int k = 0; k < kWidth; ++k) {
      const Frame scalar(ns[k]);
      const Vec3f o = scalar.toLocal(wo[k]), i = scalar.toLocal(wi[k]);
      expectClose(woL.x[k], o.x, "wo.x", k, 0.1f);
      expectClose(woL.z[k], o.z, "wo.z", k, 0.1f);
      expectClose(wiL.y[k], i.y, "wi.y", k, 0.1f);
      expectClose(back.x[k], wi[k].x, "toWorld", k, 0.1f);
      const float a = alpha[k];
      const Vec3f fs =
          microfacet_reflection::evalCos(o, i, a, microfacet_reflection::Fresnel::One, Vec3f(0.0f));
      expectClose(f[k], fs.x, "f cos", k);
      expectClose(pdf[k], microfacet_reflection::pdf(o, i, a), "pdf", k);
      nonzero += f[k] > 0;
      const Vec3f m = ggx::sampleVisibleNormal(o, a, {u0[k], u1[k]});
      expectClose(wm.x[k], m.x, "wm.x", k, 0.1f);
      expectClose(wm.z[k], m.z, "wm.z", k, 0.1f);
    }
  }
  EXPECT_GT(nonzero, 800);  // the comparisons saw the lobe, not only its zeros
}

}  // namespace
}  // namespace illum
