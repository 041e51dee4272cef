// Anisotropic GGX (Trowbridge-Reitz) in a local frame (+Z = normal, +X = tangent): widths
// alphaX along the tangent and alphaY along the bitangent. With alphaX = alphaY it is the
// isotropic distribution of common/microfacet.h; that file stays as it is so that the illum
// table's lobes keep their exact arithmetic (and the golden images their bits).
#pragma once

#include <cmath>

#include "core/math.h"

namespace illum::ggx_aniso {

struct Alpha {
  float x = 1, y = 1;
};

inline float D(const Vec3f& wm, Alpha a) {
  if (wm.z <= 0) return 0;
  const float ex = wm.x / a.x, ey = wm.y / a.y;
  const float t = ex * ex + ey * ey + wm.z * wm.z;
  return 1 / (kPi * a.x * a.y * t * t);
}

// Smith Lambda with the projected roughness of direction w (Heitz 2014, eq. 80).
inline float lambda(const Vec3f& w, Alpha a) {
  const float c2 = w.z * w.z;
  if (c2 <= 0) return INFINITY;
  // alpha(phi)^2 tan^2(theta) = (x^2 alphaX^2 + y^2 alphaY^2) / z^2.
  const float t = (w.x * w.x * a.x * a.x + w.y * w.y * a.y * a.y) / c2;
  return 0.5f * (-1 + std::sqrt(1 + t));
}

inline float G1(const Vec3f& w, Alpha a) { return 1 / (1 + lambda(w, a)); }

// Height-correlated masking-shadowing (Heitz 2014).
inline float G2(const Vec3f& wo, const Vec3f& wi, Alpha a) {
  return 1 / (1 + lambda(wo, a) + lambda(wi, a));
}

inline float visibleNormalPdf(const Vec3f& wo, const Vec3f& wm, Alpha a) {
  const float cosOM = dot(wo, wm);
  if (cosOM <= 0 || wo.z <= 0) return 0;
  return G1(wo, a) * cosOM * D(wm, a) / wo.z;
}

// Visible-normal sampling (Heitz 2018, "Sampling the GGX Distribution of Visible Normals"),
// with the spherical-cap form of the hemisphere step (Dupuy & Benyoub 2023).
inline Vec3f sampleVisibleNormal(const Vec3f& wo, Alpha a, Vec2f u) {
  const Vec3f woStd = normalize(Vec3f(wo.x * a.x, wo.y * a.y, wo.z));
  const float phi = 2 * kPi * u.x;
  const float z = (1 - u.y) * (1 + woStd.z) - woStd.z;
  const float sinTheta = safeSqrt(1 - z * z);
  const Vec3f h = Vec3f(sinTheta * std::cos(phi), sinTheta * std::sin(phi), z) + woStd;
  return normalize(Vec3f(h.x * a.x, h.y * a.y, std::max(h.z, 0.0f)));
}

}  // namespace illum::ggx_aniso
