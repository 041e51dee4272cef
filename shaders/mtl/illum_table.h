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

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "common/surface_interaction.h"
#include "lobes/bsdf.h"
#include "mtl/material_params.h"
#include "mtl/mtl_inputs.h"
#include "mtl/policy.h"
#include "mtl/principled.h"

namespace illum {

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
inline Bsdf buildModelBsdf(const MaterialParams& p, const SurfaceInteraction& c) {
  Bsdf bsdf(c.ns, c.ng, c.wo);
  Vec3f albedo[Bsdf::kMaxLobes];
  const int n = appendModelLobes(p, c, bsdf, albedo);
  applyEnergyRule(bsdf.lobes(), n, albedo);
  bsdf.finalize();
  return bsdf;
}
// (Two calls, so that each builder returns its one named Bsdf in place: a function returning
// either a named Bsdf or another call's result copies the named one.)
inline Bsdf buildBsdf(const MaterialParams& p, const SurfaceInteraction& c) {
  return p.pbr.enabled ? buildPrincipledBsdf(p, c) : buildModelBsdf(p, c);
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
  if (p.unlit || p.matte || p.pbr.enabled) return false;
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

// The summary of a metal/rough material: its lobes at normal incidence, with their inputs.
inline std::string describePrincipled(const MaterialParams& p) {
  const PbrParams& q = p.pbr;
  const Bsdf bsdf = buildBsdf(p, referenceContext(1.0f));
  std::string out = "metal/rough: ";
  const ggx_aniso::Alpha a = pbrAlpha(q.roughness, q.aniso);
  const char* ms = q.compensate ? ", multiple scattering compensated" : "";
  for (int i = 0; i < bsdf.lobeCount(); ++i) {
    if (i > 0) out += " + ";
    switch (PbrLobe(bsdf.lobes()[i].tag)) {
      case PbrLobe::Diffuse:
        out += "Lambert(base " + formatColor(p.kd) + " x (1 - Pm " + formatFloat(q.metallic) +
               ") under the specular layer)";
        break;
      case PbrLobe::Specular:
        out += std::string(bsdf.lobes()[i].kind == LobeKind::Mirror ? "mirror" : "GGX") +
               " specular(alpha " +
               (q.anisotropic() ? formatFloat(a.x) + " x " + formatFloat(a.y) + " (aniso " +
                                      formatFloat(q.aniso) + ", rotation " +
                                      formatFloat(q.anisoRotation) + " turn)"
                                : formatFloat(a.x)) +
               " = Pr^2, Schlick F0 = mix(" + formatFloat(q.dielectricF0) + ", base, Pm " +
               formatFloat(q.metallic) + ")" + ms + ")";
        break;
      case PbrLobe::Sheen:
        out += "sheen(Ps " + formatFloat(q.sheen) + ", Charlie, roughness " +
               formatFloat(principled_sheen::kRoughness) + ")";
        break;
      case PbrLobe::Clearcoat:
        out += "clearcoat(Pc " + formatFloat(q.clearcoat) + ", alpha " +
               formatFloat(sqr(q.clearcoatRoughness)) + " = Pcr^2, F0 0.04" + ms + ")";
        break;
    }
  }
  if (bsdf.lobeCount() == 0) out += "black: no lobe reflects anything";
  if (p.traceOff) out += "; ray trace off";
  return out;
}

// The classic policy's equation for the material's model (obj-mtl-spec.md §2.3.2).
inline std::string describeClassic(const MaterialParams& p) {
  static const char* const kEquations[11] = {
      "Kd",
      "Ka Ia + Kd D",
      "Ka Ia + Kd D + Ks S",
      "Ka Ia + Kd D + Ks (S + Ir)",
      "Ka Ia + Kd D + Ks (S + Ir), d raised to max(d, mean(Ks (S + Ir)))",
      "Ka Ia + Kd D + Ks (S_F + Fr(N.V) Ir), Fr Schlick with F0 = Ks",
      "Ka Ia + Kd D + Ks (S + Ir) + (1 - Ks) Tf It",
      "Ka Ia + Kd D + Ks (S_F + Fr(N.V) Ir) + (1 - Fr(N.V)) Tf It",
      "Ka Ia + Kd D + Ks (S + Ir), Ir from refl / the environment only",
      "as 4, Ir from refl / the environment only",
      "shadow matte: black, alpha = 1 - shadowed / unshadowed light",
  };
  return std::string("classic (1995 equations, not energy conserving): ") + kEquations[p.model] +
         "; Ka " + formatColor(p.ka) + ", Kd " + formatColor(p.kd) + ", Ks " + formatColor(p.ks) +
         ", Ns " + formatFloat(p.ns);
}

inline void interpretPbrKeys(const MtlInputs& in, MaterialInterpretation& out);
inline void interpretBlender(const MtlInputs& in, MaterialInterpretation& out);

inline MaterialInterpretation interpretMtl(const MtlInputs& in, Policy policy = kDefaultPolicy) {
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
  // (Blender 3.4's importer does not read Tr: interpretBlender says so.)
  const bool readsTr = in.hasTr && policy != Policy::Blender;
  p.d = in.hasD ? clamp01(in.d) : (readsTr ? clamp01(1 - in.Tr) : 1.0f);
  p.halo = in.dHalo;
  // Exporters often write both; only a disagreement is worth a note (spec §5: d wins).
  if (in.hasD && readsTr && std::fabs(clamp01(in.d) - clamp01(1 - in.Tr)) > 1e-6f)
    out.notes.push_back("d " + formatFloat(in.d) + " and Tr " + formatFloat(in.Tr) +
                        " disagree (d = 1 - Tr): d wins");
  if (!in.hasD && readsTr) out.notes.push_back("d = 1 - Tr = " + formatFloat(p.d));
  // Some exporters write Tr as opacity (spec §4.2): a material that Tr alone makes invisible
  // is said at render time, not only by illum info.
  if (!in.hasD && readsTr && p.d == 0)
    out.warnings.push_back("Tr " + formatFloat(in.Tr) +
                           " makes it invisible (d = 1 - Tr = 0); if its exporter wrote Tr as "
                           "opacity, write d 1 instead");
  // map_Tr is a transparency map, read as Tr is (obj-mtl-spec.md §4.8): map_d wins over it.
  if (in.hasMapD && in.hasMapTr) out.notes.push_back("map_d and map_Tr both given: map_d wins");
  if (!in.hasMapD && in.hasMapTr) out.notes.push_back("map_Tr: d x (1 - map_Tr)");

  // Which model: missing -> 2 if Ks > 0 else 1; floats rounded; out of range -> 2 (spec §5.33).
  // The range is the written value's (README: values outside 0-10 render as 2), so -0.4 is 2,
  // not 0. The MTL parser warns at the statement; the note tells info's reader.
  if (in.hasIllum) {
    p.illumWritten = int(std::lround(std::clamp(in.illum, -1e6f, 1e6f)));  // no int overflow
    p.model = p.illumWritten;
    if (in.illum < 0 || in.illum > 10) {
      out.notes.push_back("illum " + formatFloat(in.illum) + " is outside 0-10: illum 2");
      p.model = 2;
    } else if (in.illum != std::round(in.illum)) {
      out.notes.push_back("illum " + formatFloat(in.illum) + " rounded to " +
                          std::to_string(p.model));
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

  if (policy == Policy::Classic) {
    p.ka = in.hasKa ? clampColor(in.Ka, "Ka") : Vec3f(0.0f);
    out.summary = describeClassic(p);
    if (!in.pbrKeys().empty())
      out.notes.push_back("the classic policy ignores the PBR keys (" + in.pbrKeys() + ")");
    if (p.emissive()) out.summary += " + emission(Ke " + formatColor(p.ke) + ")";
    return out;
  }
  if (policy == Policy::Blender) {
    interpretBlender(in, out);
    return out;
  }
  if (!in.pbrKeys().empty()) {
    interpretPbrKeys(in, out);
    return out;
  }

  out.summary = describeModel(p);
  if (m == 1 && maxComponent(p.ks) > 0) out.notes.push_back("illum 1 has no specular: Ks unused");
  // (The matte is invisible to every ray, obj-mtl-spec.md §2.3.5: its Ke lit nothing while the
  // light count and the summary listed it.)
  if (p.matte && p.emissive()) {
    out.warnings.push_back("Ke is unused: illum 10 is a shadow matte and emits nothing");
    p.ke = Vec3f(0.0f);
  }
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

// Coverage and emission, appended to a metal/rough summary.
inline void finishPrincipledSummary(MaterialInterpretation& out) {
  const MaterialParams& p = out.params;
  out.summary = describePrincipled(p);
  if (p.hasCoverage())
    out.summary += p.halo ? ", coverage d = 1 - |N.V|(1 - " + formatFloat(p.d) + ")"
                          : ", coverage d " + formatFloat(p.d);
  if (p.emissive()) out.summary += " + emission(Ke " + formatColor(p.ke) + ", one-sided)";
}

// The base colour of the metal/rough model is an albedo: at most 1.
inline void clampBaseColor(MaterialInterpretation& out) {
  MaterialParams& p = out.params;
  if (maxComponent(p.kd) > 1) {
    out.notes.push_back("base colour Kd above 1 clamped to 1 (an albedo)");
    p.kd = min(p.kd, Vec3f(1.0f));
  }
}

// Physical policy, material with PBR keys or maps: the metal/rough model wins over the illum
// table; illum only decides whether its reflections are ray traced (8, 9: off).
inline void interpretPbrKeys(const MtlInputs& in, MaterialInterpretation& out) {
  MaterialParams& p = out.params;
  PbrParams& q = p.pbr;
  q.enabled = true;
  // The illum table's own notes (which model, which default) no longer apply.
  std::erase_if(out.notes, [](const std::string& n) { return n.rfind("no illum", 0) == 0; });
  const bool packed = in.hasMapRMA || in.hasMapORM;
  // A map alone shows unmodified (the key defaults to 1, which the map multiplies).
  q.roughness = in.hasPr ? clamp01(in.Pr) : (in.hasMapPr || packed ? 1.0f : 0.5f);
  q.metallic = in.hasPm ? clamp01(in.Pm) : (in.hasMapPm || packed ? 1.0f : 0.0f);
  q.sheen = in.hasPs ? clamp01(in.Ps) : (in.hasMapPs ? 1.0f : 0.0f);
  q.clearcoat = clamp01(in.Pc);
  q.clearcoatRoughness = clamp01(in.Pcr);
  q.aniso = clamp01(in.aniso);
  q.anisoRotation = in.anisor - std::floor(in.anisor);
  const float ni = in.hasNi && in.Ni > 0 ? std::min(std::max(in.Ni, 1e-3f), 10.0f) : 1.5f;
  p.ni = ni;
  q.dielectricF0 = dielectricF0FromIor(ni);
  const int written = p.illumWritten;
  p.unlit = p.matte = p.thinGlass = false;
  p.traceOff = written == 8 || written == 9;
  p.model = 2;
  out.notes.insert(
      out.notes.begin(),
      "PBR: " + in.pbrKeys() +
          (in.pbrKeys().find(',') == std::string::npos ? " selects" : " select") +
          " the metal/rough model; it replaces the illum table" +
          (written >= 0 ? std::string(" (illum ") + std::to_string(written) +
                              " only decides ray trace " + (p.traceOff ? "off)" : "on)")
                        : std::string()));
  if (!in.hasPr && !in.hasMapPr && !packed) out.notes.push_back("no Pr: roughness 0.5");
  if (!(in.hasNi && in.Ni > 0)) out.notes.push_back("no Ni: dielectric base of IOR 1.5 (F0 0.04)");
  if (in.hasNi && in.Ni > 0 && ni <= 1.0f)
    out.notes.push_back("Ni " + formatFloat(ni) +
                        ": the dielectric base reflects (almost) nothing");
  if (in.hasKs) out.notes.push_back("Ks unused by the metal/rough model (F0 from Ni)");
  if (in.hasNs) out.notes.push_back("Ns unused (roughness from Pr)");
  if (in.hasTf) out.notes.push_back("Tf unused: the metal/rough model has no transmission");
  if (in.hasMapRMA) out.notes.push_back("map_RMA: R roughness, G metallic (B occlusion unused)");
  if (in.hasMapORM) out.notes.push_back("map_ORM: G roughness, B metallic (R occlusion unused)");
  if (q.anisotropic())
    out.notes.push_back("anisotropy along dP/du of the texture coordinates (rotated by anisor)");
  clampBaseColor(out);
  finishPrincipledSummary(out);
}

// Blender policy: the Principled BSDF that Blender 3.4's OBJ importer builds from the
// classic statements (its importer reads no PBR keys), rendered with the metal/rough model.
// Facts of that importer (io/wavefront_obj/importer/obj_import_mtl.cc, 3.4):
//   illum 2 = highlight; 3-8 = reflection; 4, 6, 7, 9 = transparency; 4, 9 = glass;
//   specular = mean(Ks) (absent: 1 with highlight, else 0);
//   roughness = 1 - sqrt(clamp(Ns, 0, 1000) / 1000) (absent: 0 with highlight, else 1);
//   metallic = mean(Ka) with reflection (absent: 1), else 0;
//   IOR = Ni (absent: 1.5 for glass, 1 for transparency); alpha = d; base colour = Kd;
//   emission = Ke; Tr is not read; transmission = mean(Tf) (which illum does not render);
//   map_Kd, map_Ks, map_Ns, map_refl, map_Ke, map_d replace Base Color, Specular, Roughness,
//   Metallic, Emission and Alpha (the image's alpha channel: 1 for an image without one);
//   bump = normal map of strength max(0, -bm), whose default is -1 (so 0 without -bm); only
//   the options -o -s -bm -type are read (SceneTextures::load).
// Principled (3.4) reflects dielectric specular with F0 = 0.08 specular (IOR only refracts).
inline void interpretBlender(const MtlInputs& in, MaterialInterpretation& out) {
  MaterialParams& p = out.params;
  PbrParams& q = p.pbr;
  q.enabled = true;
  out.notes.clear();
  const int illum = in.hasIllum ? int(std::lround(in.illum)) : -1;
  const bool highlight = illum == 2;
  const bool reflection = illum >= 3 && illum <= 8;
  const bool transparency = illum == 4 || illum == 6 || illum == 7 || illum == 9;
  const bool glass = illum == 4 || illum == 9;
  const float specular = in.hasKs ? average(in.Ks) : (highlight ? 1.0f : 0.0f);
  q.roughness =
      in.hasNs ? 1 - std::sqrt(std::clamp(in.Ns, 0.0f, 1000.0f) / 1000) : (highlight ? 0.0f : 1.0f);
  q.metallic = reflection ? (in.hasKa ? clamp01(average(in.Ka)) : 1.0f) : 0.0f;
  q.dielectricF0 = clamp01(0.08f * std::max(specular, 0.0f));
  p.ni = in.hasNi ? in.Ni : (glass ? 1.5f : transparency ? 1.0f : 1.45f);
  p.unlit = p.matte = p.thinGlass = p.traceOff = false;
  p.model = 2;
  if (in.hasMapKd) p.kd = Vec3f(1.0f);  // a linked texture replaces the socket's value
  if (in.hasMapKs) {
    p.ks = Vec3f(1.0f);
    q.specularFromKs = true;
  }
  if (in.hasMapNs) q.roughness = 1;
  if (in.hasRefl) q.metallic = 1;
  if (in.hasMapKe) p.ke = Vec3f(1.0f);
  if (in.hasMapD) p.d = 1;  // Alpha is the image's alpha alone
  out.notes.push_back(
      "blender: Principled BSDF as Blender 3.4's importer builds it: specular " +
      formatFloat(specular) + " = mean(Ks), roughness " + formatFloat(q.roughness) +
      (in.hasNs ? " = 1 - sqrt(Ns/1000)" : "") + ", metallic " + formatFloat(q.metallic) +
      (reflection ? " = mean(Ka) (illum " + std::to_string(illum) + " reflects)" : "") + ", IOR " +
      formatFloat(p.ni));
  if (transparency) out.notes.push_back("illum " + std::to_string(illum) + ": alpha blending");
  // Blender 3.4's importer sets Transmission = mean(Tf) for any illum; illum's Principled
  // model has no transmission lobe, so the policy renders such a material opaque.
  if (in.hasTf && maxComponent(in.Tf) > 0)
    out.notes.push_back("Tf: Blender 3.4 makes it Transmission " + formatFloat(average(in.Tf)) +
                        " (IOR Ni); not rendered: the blender policy has no transmission");
  if (in.hasTr) out.notes.push_back("Tr ignored (Blender 3.4's importer does not read it)");
  if (in.hasMapD)
    out.notes.push_back("map_d: Alpha is the image's alpha (1 without one); d unused");
  if (!in.pbrKeys().empty())
    out.notes.push_back("Blender 3.4's importer reads no PBR keys: " + in.pbrKeys() + " ignored");
  if (in.hasMapNs) out.notes.push_back("map_Ns: the roughness texture");
  if (in.hasRefl) out.notes.push_back("refl: the metallic texture");
  if (in.hasMapTr) out.notes.push_back("map_Tr ignored (Blender 3.4's importer reads map_d only)");
  if (in.hasBump)
    out.notes.push_back("bump: a tangent-space normal map of strength max(0, -bm), 0 without -bm");
  clampBaseColor(out);
  finishPrincipledSummary(out);
}

}  // namespace illum
