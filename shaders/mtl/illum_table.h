// The MTL interpretation ("physical" policy, DESIGN.md §4): how each illum model becomes lobes.
// This file is the one place that maps illum values to shading; later models add rows here.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "lobes/bsdf.h"
#include "mtl/mtl_inputs.h"

namespace illum {

inline constexpr const char* kPolicyName = "physical";
// Kd when a material gives none (obj-mtl-spec.md §2.1); also the default material's albedo.
inline constexpr float kDefaultKd = 0.8f;

struct MaterialParams {
  int illumWritten = -1;  // the rounded illum value as written, -1 if absent
  int model = 1;          // the model actually rendered
  bool unlit = false;     // illum 0: radiance Kd, no scattering, not a light
  Vec3f kd{kDefaultKd};   // after the energy rule
  Vec3f ks{0.0f};
  Vec3f ke{0.0f};
  float alpha = 1.0f;  // GGX roughness from Ns
  float ni = 1.0f;
  float d = 1.0f;
  bool emissive() const { return maxComponent(ke) > 0; }
};

struct MaterialInterpretation {
  MaterialParams params;
  std::string summary;             // e.g. "Lambert(Kd 0.8 0.8 0.8) + GGX(Ks 0.2, alpha 0.14)"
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
  p.alpha = alphaFromNs(in.hasNs ? in.Ns : 0.0f);
  p.ni = (in.hasNi && in.Ni > 0) ? std::min(std::max(in.Ni, 1e-3f), 10.0f) : 1.0f;
  p.d = in.hasD ? clamp01(in.d) : (in.hasTr ? clamp01(1 - in.Tr) : 1.0f);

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
  if (p.model >= 3) {
    out.warnings.push_back("illum " + std::to_string(p.model) +
                           " is not implemented yet; rendered as illum 2");
    p.model = 2;
  }

  switch (p.model) {
    case 0:
      p.unlit = true;
      out.summary = "unlit: radiance Kd " + formatColor(p.kd);
      break;
    case 1:
      p.ks = Vec3f(0.0f);
      out.summary = "Lambert(Kd " + formatColor(p.kd) + ")";
      break;
    default: {
      // Energy rule: the lobe weights of a channel may not sum above 1.
      Vec3f sum = p.kd + p.ks;
      for (int c = 0; c < 3; ++c) {
        if (sum[c] > 1) {
          p.kd[c] /= sum[c];
          p.ks[c] /= sum[c];
        }
      }
      if (maxComponent(sum) > 1) out.notes.push_back("Kd + Ks > 1: both scaled down together");
      char buf[64];
      std::snprintf(buf, sizeof buf, ", alpha %.4g", double(p.alpha));
      out.summary = "Lambert(Kd " + formatColor(p.kd) + ") + GGX reflection(Ks " +
                    formatColor(p.ks) + buf + (p.alpha < kMirrorAlpha ? ", mirror)" : ")");
      break;
    }
  }
  if (p.emissive()) out.summary += " + emission(Ke " + formatColor(p.ke) + ", one-sided)";
  return out;
}

// Builds the BSDF for a hit. `kdScale` multiplies Kd (vertex colours now, textures later).
inline Bsdf buildBsdf(const MaterialParams& p, const Vec3f& kdScale, const Vec3f& shadingNormal,
                      const Vec3f& geometricNormal) {
  Bsdf bsdf(shadingNormal, geometricNormal);
  if (p.unlit) return bsdf;
  Lobe diffuse;
  diffuse.kind = LobeKind::Lambert;
  diffuse.weight = p.kd * kdScale;
  bsdf.add(diffuse);
  if (p.model >= 2) {
    Lobe spec;
    spec.kind = LobeKind::Microfacet;
    spec.weight = p.ks;
    spec.alpha = p.alpha;
    bsdf.add(spec);
  }
  bsdf.finalize();
  return bsdf;
}

}  // namespace illum
