// The metal/rough model (obj-mtl-spec.md §4.5, DESIGN.md §4): the lobes a PBR material is made
// of at one shading point. Layering, top to bottom, each layer scaling what lies below it by
// one minus its own directional albedo from wo (the "albedo scaling" of Kulla & Conty 2017):
//
//   clearcoat  GGX, F0 0.04 (IOR 1.5), alpha = Pcr^2, weight Pc
//   sheen      Charlie sheen, white, weight Ps
//   specular   GGX, alpha = Pr^2 stretched by `aniso` (Burley 2012's aspect
//              sqrt(1 - 0.9 aniso)), Schlick with F0 = lerp(dielectric F0, base colour, Pm):
//              Schlick is affine in F0, so the metallic blend of a dielectric and a conductor
//              is one lobe
//   diffuse    Lambert(base (1 - Pm)), under the dielectric part of the specular layer
//
// Every GGX lobe carries Kulla-Conty multiple scattering (lobes/principled_specular.h). With
// base colour at most 1 the lobes can never reflect more than they receive: each layer
// reflects A and passes on at most 1 - A.
#pragma once

#include <string>

#include "common/surface_interaction.h"
#include "lobes/bsdf.h"
#include "mtl/material_params.h"

namespace illum {

// Lobe tags of the metal/rough model (Lobe::tag; the illum table's roles are below 100).
enum class PbrLobe : uint8_t { Diffuse = 100, Specular, Sheen, Clearcoat };

inline constexpr float kClearcoatF0 = 0.04f;

// Schlick F0 of a dielectric of relative IOR `ni`: ((n - 1) / (n + 1))^2.
inline float dielectricF0FromIor(float ni) { return sqr((ni - 1) / (ni + 1)); }

// GGX widths along tangent and bitangent (Burley 2012): alpha / aspect and alpha * aspect.
inline ggx_aniso::Alpha pbrAlpha(float roughness, float aniso) {
  const float a = sqr(clamp01(roughness));
  const float aspect = std::sqrt(1 - 0.9f * clamp01(aniso));
  return {std::min(a / aspect, 1.0f), a * aspect};
}

// The tangent an anisotropic lobe is aligned with: dP/du rotated about the normal by
// `rotation` full turns.
inline Vec3f rotatedTangent(const Vec3f& n, const Vec3f& tangent, float rotation) {
  Vec3f t = tangent - n * dot(n, tangent);
  if (!(lengthSquared(t) > 1e-12f)) t = Frame(n).s;
  t = normalize(t);
  if (rotation == 0) return t;
  const float phi = 2 * kPi * rotation;
  return t * std::cos(phi) + cross(n, t) * std::sin(phi);
}

inline Bsdf buildPrincipledBsdf(const MaterialParams& p, const SurfaceInteraction& c) {
  const PbrParams& q = p.pbr;
  Bsdf bsdf = q.anisotropic()
                  ? Bsdf(c.ns, c.ng, c.wo, rotatedTangent(c.ns, c.tangent, q.anisoRotation))
                  : Bsdf(c.ns, c.ng, c.wo);
  const float mu = std::max(0.0f, dot(c.ns, c.wo));
  const Vec3f base = min(max(p.kd * c.kdScale, Vec3f(0.0f)), Vec3f(1.0f));
  const float metal = clamp01(q.metallic);

  // Top down: what each layer leaves for the layers below it.
  float below = 1;
  principled_specular::Params coat;
  const float coatWeight = clamp01(q.clearcoat);
  if (coatWeight > 0) {
    const float a = std::max(sqr(clamp01(q.clearcoatRoughness)), 0.0f);
    coat.alpha = {a, a};
    coat.f0 = Vec3f(kClearcoatF0);
    if (q.compensate)
      coat.msColor =
          energy::multipleScatterColor(coat.f0, energy::lookupAvg(energy::roughnessOf(a, a)));
    below -= coatWeight * average(principled_specular::albedo(mu, coat));
  }
  float sheenWeight = clamp01(q.sheen);
  if (sheenWeight > 0) {
    // The sheen table can exceed 1 at grazing angles: normalise so the layer never gains.
    const float s = energy::sheenAlbedo(mu, principled_sheen::kRoughness);
    if (s > 1) sheenWeight /= s;
  }
  const float underSheen =
      below * (1 - sheenWeight * energy::sheenAlbedo(mu, principled_sheen::kRoughness));

  principled_specular::Params spec;
  spec.alpha = pbrAlpha(q.roughness, q.aniso);
  const Vec3f f0d(clamp01(q.dielectricF0));
  spec.f0 = lerp(f0d, base, metal);
  principled_specular::Params dielectricOnly = spec;
  dielectricOnly.f0 = f0d;
  if (q.compensate) {
    const float eAvg = energy::lookupAvg(energy::roughnessOf(spec.alpha.x, spec.alpha.y));
    // Per part, then blended, so the lobe stays exactly the metallic mix of the two.
    dielectricOnly.msColor = energy::multipleScatterColor(f0d, eAvg);
    spec.msColor = lerp(dielectricOnly.msColor, energy::multipleScatterColor(base, eAvg), metal);
  }
  const float diffuseShare =
      1 - std::min(1.0f, average(principled_specular::albedo(mu, dielectricOnly)));

  Lobe& diffuse = bsdf.append(LobeKind::Lambert);
  diffuse.tag = uint8_t(PbrLobe::Diffuse);
  diffuse.weight = base * ((1 - metal) * diffuseShare * underSheen);

  auto glossy = [&](PbrLobe tag, const principled_specular::Params& sp, float weight) {
    Lobe& l = bsdf.append(LobeKind::GgxCompensated);
    l.tag = uint8_t(tag);
    l.weight = Vec3f(weight);
    l.alpha = sp.alpha.x;
    l.alphaY = sp.alpha.y;
    l.f0 = sp.f0;
    l.msColor = sp.msColor;
    if (p.traceOff) l.flags |= LobeFlags::TraceOff;
    if (p.reflectionMap >= 0) l.flags |= LobeFlags::ReflectionMapped;
  };
  glossy(PbrLobe::Specular, spec, underSheen);
  if (sheenWeight > 0) {
    Lobe& l = bsdf.append(LobeKind::Sheen);
    l.tag = uint8_t(PbrLobe::Sheen);
    l.weight = Vec3f(sheenWeight * below);
    l.alpha = principled_sheen::kRoughness;
  }
  if (coatWeight > 0) glossy(PbrLobe::Clearcoat, coat, coatWeight);
  bsdf.finalize();
  return bsdf;
}

}  // namespace illum
