// The MTL interpretation ("physical" policy, DESIGN.md §4; obj-mtl-spec.md §2.3.4): how each
// illum model becomes lobes. This file is the one place that maps illum values to shading.
//
// | illum | lobes                                                                  | coverage d |
// |-------|------------------------------------------------------------------------|------------|
// | 0     | unlit: radiance Kd, no scattering, not a light                         | yes        |
// | 1     | Lambert(Kd)                                                            | yes        |
// | 2     | Lambert(Kd) + GGX(Ks, alpha(Ns))                                       | yes        |
// | 3     | as 2; escaping specular rays see `refl` (else the environment)         | yes        |
// | 4     | Lambert(Kd d) + GGX(Ks) + straight pass-through (1 - d)                | inside     |
// | 5     | Lambert(Kd (1 - F)) + GGX with Schlick F, F0 = Ks                      | yes        |
// | 6     | Lambert(Kd) + reflect Ks / refract (1 - Ks) Tf, sharp, no Fresnel      | yes        |
// | 7     | Lambert(Kd) + dielectric from Ni: reflect F Ks, refract (1 - F) Tf     | yes        |
// | 8     | as 3, specular rays see only `refl` / environment (ray trace off)      | yes        |
// | 9     | as 4, its reflection rays see only `refl` / environment                | inside     |
// | 10    | shadow matte: invisible; alpha = 1 - shadowed / unshadowed light       | -          |
//
// Energy rule: at every hit the per-channel sum of the lobes' albedos from wo may not exceed 1;
// when it does, every lobe of that channel is scaled down by the same factor. Tf tints refracted
// light once, on entry (from the front side); on exit the tint is 1.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "common/surface_interaction.h"
#include "lobes/bsdf.h"
#include "mtl/mtl_inputs.h"

namespace illum {

inline constexpr const char* kPolicyName = "physical";

// What one lobe of an illum model is made of: its kind of scattering and where its weight comes
// from. Each model's list below is the only statement of its lobes: buildBsdf() builds from it,
// the summary `illum info` prints is written from the lobes built, and the energy note from
// their bounds.
enum class LobeRole : uint8_t {
  Diffuse,              // Lambert(Kd)
  DiffuseDissolved,     // Lambert(Kd d): thin glass, d is the glass's opacity
  DiffuseUnderFresnel,  // Lambert(Kd (1 - F)), F = Schlick(Ks, cos)
  Gloss,                // GGX reflection(Ks, alpha(Ns)), a mirror below kMirrorAlpha
  GlossSchlick,         // GGX reflection with Schlick Fresnel, F0 = Ks
  ConstantGlass,        // sharp reflection Ks + sharp refraction (1 - Ks) Tf through Ni
  FresnelGlass,         // smooth dielectric from Ni: reflection F Ks, refraction (1 - F) Tf
  PassThrough,          // straight on, unbent, weight 1 - d
};

struct IllumModel {
  int lobeCount;
  LobeRole lobes[3];
};

// The physical policy's illum table (obj-mtl-spec.md §2.3.4, DESIGN.md §4). Models 0 (unlit)
// and 10 (shadow matte) scatter nothing.
inline constexpr IllumModel kIllumModels[11] = {
    {0, {}},                                                                    // 0
    {1, {LobeRole::Diffuse}},                                                   // 1
    {2, {LobeRole::Diffuse, LobeRole::Gloss}},                                  // 2
    {2, {LobeRole::Diffuse, LobeRole::Gloss}},                                  // 3
    {3, {LobeRole::DiffuseDissolved, LobeRole::Gloss, LobeRole::PassThrough}},  // 4
    {2, {LobeRole::DiffuseUnderFresnel, LobeRole::GlossSchlick}},               // 5
    {2, {LobeRole::Diffuse, LobeRole::ConstantGlass}},                          // 6
    {2, {LobeRole::Diffuse, LobeRole::FresnelGlass}},                           // 7
    {2, {LobeRole::Diffuse, LobeRole::Gloss}},                                  // 8
    {3, {LobeRole::DiffuseDissolved, LobeRole::Gloss, LobeRole::PassThrough}},  // 9
    {0, {}},                                                                    // 10
};
// Kd when a material gives none (obj-mtl-spec.md §2.1); also the default material's albedo.
inline constexpr float kDefaultKd = 0.8f;
// Ni written as 0 means "unset" (§2.5); refractive models then use glass.
inline constexpr float kDefaultRefractiveNi = 1.5f;

struct MaterialParams {
  int illumWritten = -1;   // the rounded illum value as written, -1 if absent
  int model = 1;           // the model rendered (0-10)
  bool unlit = false;      // illum 0
  bool matte = false;      // illum 10
  bool thinGlass = false;  // illum 4, 9: d is the glass's opacity, not coverage
  bool traceOff = false;   // illum 8, 9
  Vec3f kd{kDefaultKd};
  Vec3f ks{0.0f};
  Vec3f ke{0.0f};
  Vec3f tf{1.0f};
  float alpha = 1.0f;  // GGX roughness from Ns
  float ns = 0.0f;     // Ns as written (map_Ns multiplies it before the roughness mapping)
  float ni = 1.0f;
  float d = 1.0f;
  bool halo = false;            // d -halo: d = 1 - |N.V| (1 - d)
  bool dissolveMapped = false;  // map_d varies d over the surface
  int reflectionMap = -1;       // `refl` environment for escaping specular rays; -1 = none

  bool emissive() const { return maxComponent(ke) > 0; }
  // The dissolve value seen along a direction making cosine `cosNV` with the normal.
  float dissolve(float cosNV) const { return halo ? 1 - std::fabs(cosNV) * (1 - d) : d; }
  // Whether d acts as stochastic coverage at hits (every model but 4, 9, 10).
  bool hasCoverage() const { return !thinGlass && !matte && (halo || d < 1 || dissolveMapped); }
  // Whether shadow rays can pass (partly) through it: coverage, thin glass, the matte.
  bool shadowTransparent() const { return matte || hasCoverage() || thinGlass; }
};

struct MaterialInterpretation {
  MaterialParams params;
  std::string summary;             // e.g. "Lambert(Kd 0.8) + GGX reflection(Ks 0.2, alpha 0.14)"
  std::vector<std::string> notes;  // why: defaults taken, clamps, substitutions
  std::vector<std::string> warnings;
};

// alpha(Ns) = sqrt(2 / (Ns + 2)): the GGX width matching a Blinn-Phong exponent (Walter et al.
// 2007); Ns <= 0 gives alpha 1.
inline float alphaFromNs(float ns) { return std::sqrt(2.0f / (std::max(ns, 0.0f) + 2.0f)); }

inline std::string formatColor(const Vec3f& c) {
  char buf[96];
  if (c.x == c.y && c.y == c.z)
    std::snprintf(buf, sizeof buf, "%g", double(c.x));
  else
    std::snprintf(buf, sizeof buf, "%g %g %g", double(c.x), double(c.y), double(c.z));
  return buf;
}

inline std::string formatFloat(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", double(v));
  return buf;
}

// Scales every lobe so that the per-channel sum of albedos from wo is at most 1.
inline void applyEnergyRule(Lobe* lobes, int count, const Vec3f* albedos) {
  Vec3f sum(0.0f);
  for (int i = 0; i < count; ++i) sum += albedos[i];
  if (maxComponent(sum) <= 1) return;
  Vec3f scale(1.0f);
  for (int c = 0; c < 3; ++c)
    if (sum[c] > 1) scale[c] = 1 / sum[c];
  for (int i = 0; i < count; ++i) {
    // A dielectric's split is computed from the unscaled Ks (the constant split's 1 - Ks would
    // grow if Ks shrank), then scaled as a whole.
    if (lobes[i].kind == LobeKind::Dielectric)
      lobes[i].energyScale *= scale;
    else
      lobes[i].weight *= scale;
  }
}

// Appends the lobes of the material's illum model (kIllumModels) at this shading point, with
// each lobe's directional albedo from wo in `albedo` (for the energy rule). Returns the count.
inline int appendModelLobes(const MaterialParams& p, const SurfaceInteraction& c, Bsdf& bsdf,
                            Vec3f* albedo) {
  const float cosO = std::max(0.0f, dot(c.ns, c.wo));
  const Vec3f kd = p.kd * c.kdScale;
  int n = 0;
  auto append = [&](LobeKind kind, LobeRole role) -> Lobe& {
    Lobe& l = bsdf.append(kind);
    l.tag = uint8_t(role);
    return l;
  };
  auto gloss = [&](LobeRole role) -> Lobe& {
    Lobe& l = append(LobeKind::Microfacet, role);
    l.alpha = p.alpha;
    l.weight = p.ks;
    if (p.traceOff) l.flags |= LobeFlags::TraceOff;
    if (p.reflectionMap >= 0) l.flags |= LobeFlags::ReflectionMapped;
    return l;
  };
  const IllumModel& model = kIllumModels[p.model];
  for (int k = 0; k < model.lobeCount; ++k) {
    const LobeRole role = model.lobes[k];
    switch (role) {
      case LobeRole::Diffuse:
        albedo[n++] = append(LobeKind::Lambert, role).weight = kd;
        break;
      case LobeRole::DiffuseDissolved:
        albedo[n++] = append(LobeKind::Lambert, role).weight = kd * clamp01(p.dissolve(cosO));
        break;
      case LobeRole::DiffuseUnderFresnel:
        // What the Fresnel-weighted specular lobe takes at this angle the diffuse lobe cannot
        // also reflect.
        albedo[n++] = append(LobeKind::Lambert, role).weight =
            kd * (Vec3f(1.0f) - fresnelSchlick(p.ks, cosO));
        break;
      case LobeRole::Gloss:
        albedo[n++] = gloss(role).weight;
        break;
      case LobeRole::GlossSchlick: {
        Lobe& g = gloss(role);
        g.fresnel = microfacet_reflection::Fresnel::Schlick;
        g.f0 = p.ks;
        g.weight = Vec3f(1.0f);
        albedo[n++] = fresnelSchlick(p.ks, cosO);
        break;
      }
      case LobeRole::ConstantGlass:
      case LobeRole::FresnelGlass: {
        Lobe& glass = append(LobeKind::Dielectric, role);
        const bool constant = role == LobeRole::ConstantGlass;
        glass.split = constant ? DielectricSplit::Constant : DielectricSplit::Fresnel;
        glass.eta = c.front ? p.ni : 1 / p.ni;
        glass.weight = p.ks;
        glass.transmit = c.front ? p.tf : Vec3f(1.0f);
        if (p.reflectionMap >= 0) glass.flags |= LobeFlags::ReflectionMapped;
        const Vec3f wo(0, 0, cosO);
        dielectric::Split s =
            constant ? dielectric::constantSplit(wo, glass.eta, glass.weight, glass.transmit)
                     : dielectric::fresnelSplit(wo, glass.eta, glass.weight, glass.transmit);
        albedo[n++] = s.reflectWeight + s.transmitWeight;
        break;
      }
      case LobeRole::PassThrough:
        albedo[n++] = append(LobeKind::PassThrough, role).weight =
            Vec3f(1 - clamp01(p.dissolve(cosO)));
        break;
    }
  }
  return n;
}

// Builds the BSDF for a hit of a material that scatters (not unlit, not matte): the model's
// lobes, the energy rule, then finalize(). Lobes are written in place into the Bsdf (no copies
// on the hot path).
inline Bsdf buildBsdf(const MaterialParams& p, const SurfaceInteraction& c) {
  Bsdf bsdf(c.ns, c.ng, c.wo);
  Vec3f albedo[Bsdf::kMaxLobes];
  const int n = appendModelLobes(p, c, bsdf, albedo);
  applyEnergyRule(bsdf.lobes(), n, albedo);
  bsdf.finalize();
  return bsdf;
}

// A shading context at incidence cos(theta) = cosO on the front side, for describing and
// bounding a material away from any hit.
inline SurfaceInteraction referenceContext(float cosO) {
  SurfaceInteraction c;
  c.ns = c.ng = Vec3f(0, 0, 1);
  c.wo = Vec3f(std::sqrt(std::max(0.0f, 1 - cosO * cosO)), 0, cosO);
  return c;
}

// Whether the lobes' albedos can sum above 1 in a channel (the energy rule then scales them):
// checked at normal, oblique and grazing incidence.
inline bool lobeWeightsCanExceedOne(const MaterialParams& p) {
  if (p.unlit || p.matte) return false;
  for (float cosO : {1.0f, 0.5f, 0.05f}) {
    Bsdf bsdf;
    Vec3f albedo[Bsdf::kMaxLobes];
    const int n = appendModelLobes(p, referenceContext(cosO), bsdf, albedo);
    Vec3f sum(0.0f);
    for (int i = 0; i < n; ++i) sum += albedo[i];
    if (maxComponent(sum) > 1) return true;
  }
  return false;
}

// The summary `illum info` prints: the lobes built for the material at normal incidence (lobes
// that reflect nothing are absent), in the table's words, with the material's values.
inline std::string describeModel(const MaterialParams& p) {
  if (p.unlit) return "unlit: radiance Kd " + formatColor(p.kd);
  if (p.matte) return "shadow matte: invisible; alpha = 1 - shadowed/unshadowed light";
  const std::string kd = "Kd " + formatColor(p.kd);
  const std::string spec = "Ks " + formatColor(p.ks) + ", alpha " + formatFloat(p.alpha) +
                           (p.alpha < kMirrorAlpha ? ", mirror" : "");
  const std::string trace = p.traceOff ? ", ray trace off" : "";
  const Bsdf bsdf = buildBsdf(p, referenceContext(1.0f));
  std::string out = p.thinGlass ? "thin glass: " : "";
  for (int i = 0; i < bsdf.lobeCount(); ++i) {
    if (i > 0) out += " + ";
    switch (LobeRole(bsdf.lobes()[i].tag)) {
      case LobeRole::Diffuse:
        out += "Lambert(" + kd + ")";
        break;
      case LobeRole::DiffuseDissolved:
        out += "Lambert(" + kd + " x d)";
        break;
      case LobeRole::DiffuseUnderFresnel:
        out += "Lambert(" + kd + " x (1 - F))";
        break;
      case LobeRole::Gloss:
        out += "GGX reflection(" + spec + (p.thinGlass ? ", not dissolved" : "") + trace + ")";
        break;
      case LobeRole::GlossSchlick:
        out += "GGX reflection(Schlick F, F0 = " + spec + trace + ")";
        break;
      case LobeRole::ConstantGlass:
        out += "sharp reflection(Ks " + formatColor(p.ks) + ") + sharp refraction((1 - Ks) x Tf " +
               formatColor(p.tf) + ", Ni " + formatFloat(p.ni) + "), constant split";
        break;
      case LobeRole::FresnelGlass:
        out += "smooth dielectric(Ni " + formatFloat(p.ni) + "): reflection F x Ks " +
               formatColor(p.ks) + ", refraction (1 - F) x Tf " + formatColor(p.tf);
        break;
      case LobeRole::PassThrough:
        out += "straight pass-through(1 - d)";
        break;
    }
  }
  if (bsdf.lobeCount() == 0) out += "black: no lobe reflects or transmits anything";
  if (p.model == 3 || p.model == 8)
    out += p.traceOff ? "; reflections see only refl / the environment"
                      : "; escaping reflections see refl, else the environment";
  return out;
}

inline MaterialInterpretation interpretMtl(const MtlInputs& in) {
  MaterialInterpretation out;
  MaterialParams& p = out.params;
  auto clampColor = [&](Vec3f c, const char* name) {
    if (c.x < 0 || c.y < 0 || c.z < 0) {
      out.notes.push_back(std::string(name) + " negative components clamped to 0");
      c = max(c, Vec3f(0.0f));
    }
    return c;
  };

  p.kd = in.hasKd ? clampColor(in.Kd, "Kd") : Vec3f(in.hasMapKd ? 1.0f : kDefaultKd);
  if (!in.hasKd)
    out.notes.push_back(in.hasMapKd ? "no Kd: 1 so that map_Kd shows unmodified"
                                    : "no Kd: default 0.8");
  p.ks = in.hasKs ? clampColor(in.Ks, "Ks") : Vec3f(0.0f);
  p.ke = in.hasKe ? clampColor(in.Ke, "Ke") : Vec3f(0.0f);
  p.tf = in.hasTf ? clampColor(in.Tf, "Tf") : Vec3f(1.0f);
  p.ns = in.hasNs ? std::max(in.Ns, 0.0f) : 0.0f;
  p.alpha = alphaFromNs(p.ns);
  p.d = in.hasD ? clamp01(in.d) : (in.hasTr ? clamp01(1 - in.Tr) : 1.0f);
  p.halo = in.dHalo;
  if (in.hasD && in.hasTr) out.notes.push_back("both d and Tr given: d wins");
  if (!in.hasD && in.hasTr) out.notes.push_back("d = 1 - Tr = " + formatFloat(p.d));

  // Which model: missing -> 2 if Ks > 0 else 1; floats rounded; out of range -> 2 (spec §5.33).
  if (in.hasIllum) {
    p.illumWritten = int(std::lround(in.illum));
    p.model = p.illumWritten;
    if (p.model < 0 || p.model > 10) {
      out.warnings.push_back("illum " + std::to_string(p.illumWritten) +
                             " is outside 0-10; rendered as illum 2");
      p.model = 2;
    }
  } else {
    p.model = maxComponent(p.ks) > 0 ? 2 : 1;
    out.notes.push_back(std::string("no illum: ") + (p.model == 2 ? "2 (Ks > 0)" : "1 (Ks = 0)"));
  }
  const int m = p.model;
  p.unlit = m == 0;
  p.matte = m == 10;
  p.thinGlass = m == 4 || m == 9;
  p.traceOff = m == 8 || m == 9;

  const bool refractive = m == 6 || m == 7;
  if (in.hasNi && in.Ni > 0) {
    p.ni = std::min(std::max(in.Ni, 1e-3f), 10.0f);
  } else {
    p.ni = refractive ? kDefaultRefractiveNi : 1.0f;
    if (refractive)
      out.notes.push_back(std::string(in.hasNi ? "Ni 0 means unset" : "no Ni") + ": glass, Ni 1.5");
  }
  if (refractive && p.ni < 1) out.notes.push_back("Ni < 1: the inside is optically thinner");

  out.summary = describeModel(p);
  if (m == 1 && maxComponent(p.ks) > 0) out.notes.push_back("illum 1 has no specular: Ks unused");
  // refl serves the specular lobes (obj-mtl-spec.md §5 item 31); models without one ignore it.
  if (in.hasRefl) {
    if (m == 0 || m == 1 || m == 10)
      out.warnings.push_back("refl is unused: illum " + std::to_string(m) +
                             " has no specular lobe");
    else
      out.notes.push_back(p.traceOff ? "its reflections see only the refl map"
                                     : "reflections that leave the scene see the refl map");
  }
  if (p.hasCoverage())
    out.summary += p.halo ? ", coverage d = 1 - |N.V|(1 - " + formatFloat(p.d) + ")"
                          : ", coverage d " + formatFloat(p.d);
  if (p.thinGlass) out.summary += p.halo ? ", d from -halo" : ", d " + formatFloat(p.d);
  if (p.emissive()) out.summary += " + emission(Ke " + formatColor(p.ke) + ", one-sided)";
  // Can the lobe weights exceed 1 in some channel? Then the energy rule will scale them.
  if (lobeWeightsCanExceedOne(p))
    out.notes.push_back(
        "lobe weights can sum above 1: scaled down together at each hit "
        "(energy rule)");
  return out;
}

}  // namespace illum
