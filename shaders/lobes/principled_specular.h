// GGX reflection of the metal/rough model: anisotropic widths, Schlick Fresnel with a per-
// channel F0, visible-normal sampling (Heitz 2018), and Kulla & Conty's (2017) multiple-
// scattering lobe, which returns the energy single scattering loses between microfacets:
//
//   f_ms(wo, wi) = Fms (1 - E(mu_o)) (1 - E(mu_i)) / (pi (1 - Eavg)),
//
// reciprocal, and integrating to Fms (1 - E(mu_o)) over wi. With F0 = 1 (Fms = 1) the lobe
// reflects exactly what it receives at every roughness. It is sampled by a mixture: visible
// normals with probability E(mu_o), cosine-weighted directions otherwise.
#pragma once

#include "common/energy_compensation.h"
#include "common/fresnel.h"
#include "common/microfacet_aniso.h"
#include "core/warp.h"
#include "lobes/lobe_sample.h"

namespace illum::principled_specular {

struct Params {
  ggx_aniso::Alpha alpha;
  Vec3f f0{1.0f};
  Vec3f msColor{0.0f};  // Kulla-Conty Fms; 0 turns the compensation off
};

inline float row(const Params& p) { return energy::roughnessOf(p.alpha.x, p.alpha.y); }
inline bool compensated(const Params& p) { return maxComponent(p.msColor) > 0; }

// Probability of sampling the multiple-scattering branch from wo.
inline float msProbability(const Params& p, float cosO) {
  return compensated(p) ? clamp01(1 - energy::albedo(cosO, row(p))) : 0.0f;
}

// Single scattering f * cos.
inline Vec3f evalSingleCos(const Vec3f& wo, const Vec3f& wi, const Params& p) {
  if (wo.z <= 0 || wi.z <= 0) return Vec3f(0.0f);
  const Vec3f wm = normalize(wo + wi);
  if (wm.z <= 0) return Vec3f(0.0f);
  const float v = ggx_aniso::D(wm, p.alpha) * ggx_aniso::G2(wo, wi, p.alpha) / (4 * wo.z);
  return fresnelSchlick(p.f0, dot(wo, wm)) * v;
}

// Multiple scattering f * cos.
inline Vec3f evalMultipleCos(const Vec3f& wo, const Vec3f& wi, const Params& p) {
  if (!compensated(p) || wo.z <= 0 || wi.z <= 0) return Vec3f(0.0f);
  const float r = row(p);
  const float denom = kPi * (1 - energy::lookupAvg(r));
  if (!(denom > 1e-6f)) return Vec3f(0.0f);
  const float eo = energy::albedo(wo.z, r), ei = energy::albedo(wi.z, r);
  return p.msColor * ((1 - eo) * (1 - ei) / denom * wi.z);
}

inline Vec3f evalCos(const Vec3f& wo, const Vec3f& wi, const Params& p) {
  return evalSingleCos(wo, wi, p) + evalMultipleCos(wo, wi, p);
}

inline float pdf(const Vec3f& wo, const Vec3f& wi, const Params& p) {
  if (wo.z <= 0 || wi.z <= 0) return 0;
  const Vec3f wm = normalize(wo + wi);
  const float cosOM = dot(wo, wm);
  const float q = msProbability(p, wo.z);
  const float vndf = cosOM > 0 ? ggx_aniso::visibleNormalPdf(wo, wm, p.alpha) / (4 * cosOM) : 0;
  return (1 - q) * vndf + q * cosineHemispherePdf(wi.z);
}

inline bool sample(const Vec3f& wo, Vec2f u, const Params& p, LobeSample& s) {
  if (wo.z <= 0) return false;
  const float q = msProbability(p, wo.z);
  Vec3f wi;
  if (u.x < q) {
    wi = squareToCosineHemisphere({std::min(u.x / q, 0x1.fffffep-1f), u.y});
  } else {
    const float ux = q > 0 ? std::min((u.x - q) / (1 - q), 0x1.fffffep-1f) : u.x;
    const Vec3f wm = ggx_aniso::sampleVisibleNormal(wo, p.alpha, {ux, u.y});
    wi = reflect(wo, wm);
  }
  if (wi.z <= 0) return false;
  const float pd = pdf(wo, wi, p);
  if (!(pd > 0)) return false;
  s.wi = wi;
  s.pdf = pd;
  s.weight = evalCos(wo, wi, p) / pd;
  s.delta = false;
  return true;
}

// Directional albedo from wo from the tables: F0 (E - E5) + E5 + Fms (1 - E).
inline Vec3f albedo(float cosO, const Params& p) {
  const float r = row(p);
  const float e = energy::albedo(cosO, r), e5 = energy::albedo5(cosO, r);
  return p.f0 * (e - e5) + Vec3f(e5) + p.msColor * (1 - e);
}

}  // namespace illum::principled_specular
