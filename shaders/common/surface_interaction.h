// The one description of a ray's hit on a surface that shading uses: position, normals on the
// side the ray came from, the material and where on the triangle it is. The integrator fills it
// (mesh lookup, then texture maps perturb `ns`), buildBsdf() turns it into lobes.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/math.h"

namespace illum {

// A shading normal (interpolated or bump-mapped) whose mirror reflection of wo points into the
// surface: at smooth silhouettes and steep bumps ns can face away from the viewer, or mirror wo
// below the face, while the face itself faces wo. Lobes then have no valid direction, the path
// ends, and mirrors and glass show dark rims (a white furnace of a smooth-shaded mirror ball
// was 0.81 at its rim). Returns ns bent towards ng, in their plane, just far enough that the
// reflection of wo leaves the face at the margin min(0.9 wo.ng, 0.01) above it (the rule
// Cycles' ensure_valid_specular_reflection applies); ns itself where that already holds.
// ng and ns unit, on wo's side (dot(wo, ng) > 0).
inline bool reflectsIntoSurface(const Vec3f& ng, const Vec3f& wo, const Vec3f& ns) {
  const float margin = std::min(0.9f * dot(wo, ng), 0.01f);
  return 2 * dot(ns, wo) * dot(ns, ng) - dot(wo, ng) < margin;
}
inline Vec3f validShadingNormal(const Vec3f& ng, const Vec3f& wo, const Vec3f& ns) {
  if (!reflectsIntoSurface(ng, wo, ns)) return ns;
  const Vec3f x = normalize(ns - ng * dot(ns, ng));  // ns's direction away from ng
  if (!(lengthSquared(x) > 0)) return ng;
  // With n = cos(t) ng + sin(t) x, the reflection's height over the face is
  // a cos(2t) + b sin(2t) (a = wo.ng, b = wo.x); the largest t where it is the margin.
  const float a = dot(wo, ng), b = dot(wo, x);
  const float margin = std::min(0.9f * a, 0.01f);
  const float r = std::sqrt(a * a + b * b);
  if (!(r > 0)) return ng;
  const float twoT = std::atan2(b, a) + std::acos(std::clamp(margin / r, -1.0f, 1.0f));
  const float t = std::max(0.0f, 0.5f * twoT);
  return normalize(ng * std::cos(t) + x * std::sin(t));
}

struct SurfaceInteraction {
  Vec3f p;            // interpolated from the triangle's vertices
  Vec3f ng;           // geometric normal, flipped to wo's side
  Vec3f ns;           // shading normal, on the same side as ng
  Vec3f wo;           // unit, towards the previous vertex
  bool front = true;  // wo is on the front (counter-clockwise) side: entering the object
  uint32_t material = 0;
  uint32_t primitive = 0;  // triangle index
  float b1 = 0, b2 = 0;    // barycentrics of the triangle's vertices 1 and 2
  Vec3f kdScale{1.0f};     // vertex colour (OBJ `v x y z r g b`), multiplies Kd
  Vec3f tangent{0.0f};     // dP/du, set only for anisotropic materials (0: none)
};

}  // namespace illum
