// Sheen of the metal/rough model: the "Charlie" microfacet sheen of Estevez & Kulla 2017 with
// Neubelt & Pettineo's 2013 visibility (common/energy_compensation.h), sampled by cosine-
// weighted directions (its lobe is broad, grazing-heavy and nearly diffuse in extent).
#pragma once

#include "common/energy_compensation.h"
#include "core/warp.h"
#include "lobes/lobe_sample.h"

namespace illum::principled_sheen {

// Fixed sheen roughness: the PBR extension has no key for it (Blender 4's default, 0.5).
inline constexpr float kRoughness = 0.5f;

inline float evalCos(const Vec3f& wo, const Vec3f& wi, float r) {
  return energy::sheen::evalCos(wo, wi, r);
}
inline float pdf(const Vec3f& wo, const Vec3f& wi) {
  return (wo.z > 0 && wi.z > 0) ? cosineHemispherePdf(wi.z) : 0.0f;
}
inline bool sample(const Vec3f& wo, Vec2f u, float r, LobeSample& s) {
  if (wo.z <= 0) return false;
  s.wi = squareToCosineHemisphere(u);
  s.pdf = cosineHemispherePdf(s.wi.z);
  if (!(s.pdf > 0)) return false;
  s.weight = Vec3f(evalCos(wo, s.wi, r) / s.pdf);
  s.delta = false;
  return true;
}

}  // namespace illum::principled_sheen
