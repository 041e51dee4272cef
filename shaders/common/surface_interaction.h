// The one description of a ray's hit on a surface that shading uses: position, normals on the
// side the ray came from, the material and where on the triangle it is. The integrator fills it
// (mesh lookup, then texture maps perturb `ns`), buildBsdf() turns it into lobes.
#pragma once

#include <cstdint>

#include "core/math.h"

namespace illum {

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
