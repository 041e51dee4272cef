// The shading parameters of one material after interpretation (illum_table.h interpretMtl):
// plain data, copied per hit when texture maps change them.
#pragma once

#include <cmath>

#include "core/math.h"

namespace illum {

// Inputs of the metal/rough model (obj-mtl-spec.md §4.5; mtl/principled.h builds its lobes).
struct PbrParams {
  bool enabled = false;
  float roughness = 0.5f;  // perceptual: GGX alpha = roughness^2 (Burley 2012)
  float metallic = 0;
  float sheen = 0;  // weight of a white sheen
  float clearcoat = 0, clearcoatRoughness = 0;
  float aniso = 0, anisoRotation = 0;  // rotation: fraction of a full turn
  float dielectricF0 = 0.04f;          // Schlick F0 of the dielectric base
  bool compensate = true;              // Kulla-Conty multiple scattering
  bool specularFromKs = false;         // blender: map_Ks is the specular level, F0 = 0.08 Ks
  bool anisotropic() const { return aniso > 0; }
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
  Vec3f ka{0.0f};               // the classic policy's ambient reflectivity (others ignore it)
  PbrParams pbr;                // the metal/rough model, when pbr.enabled (mtl/principled.h)

  bool emissive() const { return maxComponent(ke) > 0; }
  // The dissolve value seen along a direction making cosine `cosNV` with the normal.
  float dissolve(float cosNV) const { return halo ? 1 - std::fabs(cosNV) * (1 - d) : d; }
  // Whether d acts as stochastic coverage at hits (every model but 4, 9, 10).
  bool hasCoverage() const { return !thinGlass && !matte && (halo || d < 1 || dissolveMapped); }
  // Whether shadow rays can pass (partly) through it: coverage, thin glass, the matte.
  bool shadowTransparent() const { return matte || hasCoverage() || thinGlass; }
};

}  // namespace illum
