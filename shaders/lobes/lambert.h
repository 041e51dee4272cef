// Lambertian diffuse reflection: f = 1/pi (times the lobe weight, applied by the caller).
#pragma once

#include "core/warp.h"
#include "lobes/lobe_sample.h"

namespace illum::lambert {

// f * cos for unit albedo.
inline float evalCos(const Vec3f& wo, const Vec3f& wi) {
  return (wo.z > 0 && wi.z > 0) ? wi.z * kInvPi : 0.0f;
}
inline float pdf(const Vec3f& wo, const Vec3f& wi) {
  return (wo.z > 0 && wi.z > 0) ? cosineHemispherePdf(wi.z) : 0.0f;
}
inline bool sample(const Vec3f& wo, Vec2f u, LobeSample& s) {
  if (wo.z <= 0) return false;
  s.wi = squareToCosineHemisphere(u);
  s.pdf = cosineHemispherePdf(s.wi.z);
  if (s.pdf <= 0) return false;
  s.weight = Vec3f(1.0f);
  s.delta = false;
  return true;
}

}  // namespace illum::lambert
