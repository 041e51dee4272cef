// Isotropic GGX (Trowbridge-Reitz) microfacet distribution in a local frame (+Z = normal):
// distribution D, Smith masking, height-correlated shadowing-masking, and visible-normal sampling.
#pragma once

#include <cmath>

#include "core/math.h"

namespace illum::ggx {

inline float D(const Vec3f& wm, float alpha) {
  float a2 = alpha * alpha;
  float c2 = wm.z * wm.z;
  if (wm.z <= 0) return 0;
  float d = c2 * (a2 - 1) + 1;
  return a2 / (kPi * d * d);
}

// Smith Lambda for GGX: (-1 + sqrt(1 + alpha^2 tan^2 theta)) / 2.
inline float lambda(const Vec3f& w, float alpha) {
  float c2 = w.z * w.z;
  if (c2 <= 0) return INFINITY;
  float tan2 = std::max(0.0f, 1 - c2) / c2;
  return 0.5f * (-1 + std::sqrt(1 + alpha * alpha * tan2));
}

inline float G1(const Vec3f& w, float alpha) { return 1 / (1 + lambda(w, alpha)); }

// Height-correlated Smith shadowing-masking (Heitz 2014).
inline float G2(const Vec3f& wo, const Vec3f& wi, float alpha) {
  return 1 / (1 + lambda(wo, alpha) + lambda(wi, alpha));
}

// Density of visible normals for the view direction wo (wo.z > 0).
inline float visibleNormalPdf(const Vec3f& wo, const Vec3f& wm, float alpha) {
  float cosOM = dot(wo, wm);
  if (cosOM <= 0 || wo.z <= 0) return 0;
  return G1(wo, alpha) * cosOM * D(wm, alpha) / wo.z;
}

// Samples a visible normal by the spherical-cap construction of Dupuy & Benyoub 2023,
// "Sound and Complete Sampling of Visible GGX Normals" (equivalent to Heitz 2018).
inline Vec3f sampleVisibleNormal(const Vec3f& wo, float alpha, Vec2f u) {
  Vec3f woStd = normalize(Vec3f(wo.x * alpha, wo.y * alpha, wo.z));
  float phi = 2 * kPi * u.x;
  float z = (1 - u.y) * (1 + woStd.z) - woStd.z;
  float sinTheta = safeSqrt(1 - z * z);
  Vec3f cap(sinTheta * std::cos(phi), sinTheta * std::sin(phi), z);
  Vec3f h = cap + woStd;
  return normalize(Vec3f(h.x * alpha, h.y * alpha, std::max(h.z, 0.0f)));
}

}  // namespace illum::ggx
