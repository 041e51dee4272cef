// The camera for a scene that does not place one (a bare OBJ, or a scene file without
// camera.from): which way is up, from where to look, and why (README, Bare OBJs).
#pragma once

#include <string>
#include <vector>

#include "core/math.h"
#include "scene/model.h"
#include "scene/scene_description.h"

namespace illum {

bool isAutoView(const std::string& name);
// "+z", "-y", or the components of a vector that is not an axis.
std::string axisName(const Vec3f& v);  // three-quarter, front, back, left, right, top, bottom

struct AutoView {
  Vec3f up{0, 1, 0};        // the model's up axis
  Vec3f front{0, 0, 1};     // the side a "front" view looks at
  Vec3f toCamera{0, 0, 1};  // unit direction from the target to the camera
  Vec3f imageUp{0, 1, 0};   // the camera's up vector
  std::string upReason;     // why `up` (given, normals, proportions, convention)
  std::string viewReason;   // the view, and any turn away from edge-on
};

// Up: camera.up when given; else the axis (Y or Z) whose faces face up much more than down
// (open models and ground planes), else Z for models at least three times as tall along Z as wide,
// else Y, the OBJ convention. Front: +Z for Y up, -Y for Z up (as Blender's front view). The
// three-quarter view looks from 35 degrees to the front's right and 25 degrees above, turned
// further when that would see an axis-aligned flat model nearly edge-on.
AutoView chooseAutoView(const TriangleMesh& mesh, const Bounds3f& bounds, const CameraDesc& desc);

// Triangles as three position indices each: a mesh's, or one chunk's share of a plain OBJ's
// counted triangles (ObjData::CountedFaces::triangleCornerParts) when `illum info` builds no
// mesh.
struct TriangleList {
  const std::vector<Vec3f>* positions = nullptr;
  const std::vector<uint32_t>* indices = nullptr;
  size_t count() const { return indices->size() / 3; }
  // The winding normal, with the triangle's area as its length times two.
  Vec3f normal(size_t t) const {
    const std::vector<Vec3f>& p = *positions;
    const uint32_t* i = &(*indices)[3 * t];
    const Vec3f& a = p[i[0]];
    return cross(p[i[1]] - a, p[i[2]] - a);
  }
  void prefetch(size_t t) const {
    const uint32_t* i = &(*indices)[3 * t];
    for (int k = 0; k < 3; ++k) __builtin_prefetch(&(*positions)[i[k]]);
  }
};
// The same choice from the triangles of all the lists alone; equal to the mesh's for the same
// triangles, in whatever order and however split.
AutoView chooseAutoView(const std::vector<TriangleList>& triangles, const Bounds3f& bounds,
                        const CameraDesc& desc);

}  // namespace illum
