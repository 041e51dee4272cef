// One vocabulary for what a lobe does and what its rays see, shared by lobes, BSDF samples and
// the integrator (after pbrt-v4's BxDFFlags and Mitsuba 3's BSDFFlags).
#pragma once

#include <cstdint>

namespace illum {

enum class LobeFlags : uint16_t {
  None = 0,
  Reflection = 1 << 0,    // wi on wo's side of the surface
  Transmission = 1 << 1,  // wi on the far side
  Diffuse = 1 << 2,       // smooth, wide density (Lambert)
  Glossy = 1 << 3,        // smooth, narrow density (rough microfacet)
  Specular = 1 << 4,      // a delta distribution: mirror, smooth glass, pass-through
  StraightOn = 1 << 5,    // wi = -wo exactly: thin glass's pass-through
  // Rays sampled from the lobe see only the reflection map / environment (ray trace off,
  // illum 8 and 9; obj-mtl-spec.md §2.3.4).
  TraceOff = 1 << 6,
  // Rays sampled from the lobe that leave the scene see the material's `refl` map instead of
  // the environment (obj-mtl-spec.md §2.10).
  ReflectionMapped = 1 << 7,
};

constexpr LobeFlags operator|(LobeFlags a, LobeFlags b) {
  return LobeFlags(uint16_t(a) | uint16_t(b));
}
constexpr LobeFlags operator&(LobeFlags a, LobeFlags b) {
  return LobeFlags(uint16_t(a) & uint16_t(b));
}
constexpr LobeFlags operator~(LobeFlags a) { return LobeFlags(uint16_t(~uint16_t(a))); }
constexpr LobeFlags& operator|=(LobeFlags& a, LobeFlags b) { return a = a | b; }
constexpr bool any(LobeFlags f) { return f != LobeFlags::None; }
constexpr bool has(LobeFlags f, LobeFlags bits) { return any(f & bits); }
// Smooth lobes have a density that light sampling can meet (MIS); specular ones do not.
constexpr bool isSmooth(LobeFlags f) { return has(f, LobeFlags::Diffuse | LobeFlags::Glossy); }

}  // namespace illum
