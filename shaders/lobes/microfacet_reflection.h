// GGX microfacet reflection with visible-normal sampling. The Fresnel factor is supplied by the
// caller as a function of cos(wo, wm) so that one lobe serves constant (F = 1, weight = Ks) and
// Schlick (F0 = Ks) reflection alike.
#pragma once

#include "common/fresnel.h"
#include "common/microfacet.h"
#include "lobes/lobe_sample.h"

namespace illum::microfacet_reflection {

enum class Fresnel : uint8_t { One, Schlick };

inline Vec3f fresnel(Fresnel kind, const Vec3f& f0, float cosOM) {
  return kind == Fresnel::Schlick ? fresnelSchlick(f0, cosOM) : Vec3f(1.0f);
}

// f * cos.
inline Vec3f evalCos(const Vec3f& wo, const Vec3f& wi, float alpha, Fresnel kind, const Vec3f& f0) {
  if (wo.z <= 0 || wi.z <= 0) return Vec3f(0.0f);
  Vec3f wm = normalize(wo + wi);
  if (wm.z <= 0) return Vec3f(0.0f);
  float value = ggx::D(wm, alpha) * ggx::G2(wo, wi, alpha) / (4 * wo.z);
  return fresnel(kind, f0, dot(wo, wm)) * value;
}

inline float pdf(const Vec3f& wo, const Vec3f& wi, float alpha) {
  if (wo.z <= 0 || wi.z <= 0) return 0;
  Vec3f wm = normalize(wo + wi);
  float cosOM = dot(wo, wm);
  if (cosOM <= 0) return 0;
  return ggx::visibleNormalPdf(wo, wm, alpha) / (4 * cosOM);
}

inline bool sample(const Vec3f& wo, Vec2f u, float alpha, Fresnel kind, const Vec3f& f0,
                   LobeSample& s) {
  if (wo.z <= 0) return false;
  Vec3f wm = ggx::sampleVisibleNormal(wo, alpha, u);
  Vec3f wi = reflect(wo, wm);
  if (wi.z <= 0) return false;
  float p = pdf(wo, wi, alpha);
  if (!(p > 0)) return false;
  s.wi = wi;
  s.pdf = p;
  s.weight = evalCos(wo, wi, alpha, kind, f0) / p;
  s.delta = false;
  return true;
}

}  // namespace illum::microfacet_reflection
