// Real displacement for `disp` (obj-mtl-spec.md §2.9, §5 items 49, 51, 53): the triangles of
// displaced materials are uniformly subdivided and their vertices moved along the interpolated
// normal by scale·height, then smooth normals are recomputed.
//
// Tessellation rate: every affected triangle is cut into N² triangles (N segments per edge),
//   N = clamp(round(kDisplacementBaseSegments · rate), 1, kDisplacementMaxSegments),
// where rate is the `-s` w component of the `disp` map (spec: "w controls how finely the surface
// is tessellated"; default 1 → N = 8). One N (the largest over the displaced materials) is used
// for the whole mesh, so every shared edge is cut the same way on both sides. When
// affected·N² would exceed maxTriangles, N is lowered until it fits (with a warning).
// Scale: P' = P + N·(scale · height(...)), height in object-space units (spec §5 item 51); the
// renderer passes the map value after -mm as height and scale = 1 unless it decides otherwise.
//
// Watertightness: positions stay shared. New edge points are keyed by the edge's two position
// indices, so a point on an edge is created (and displaced) once for every triangle using that
// edge; original vertices are displaced once too. Faces without texcoords are left alone (the
// spec skips maps on them). Edges between displaced and non-displaced triangles are not
// stitched (the non-displaced side is not subdivided): keep displacement inside one material
// region or fade the height to 0 at its border.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "core/diagnostics.h"
#include "core/math.h"
#include "scene/model.h"

namespace illum {

inline constexpr int kDisplacementBaseSegments = 8;
inline constexpr int kDisplacementMaxSegments = 256;
inline constexpr size_t kDisplacementDefaultMaxTriangles = size_t(8) << 20;

struct MaterialDisplacement {
  bool enabled = false;
  float scale = 1.0f;  // multiplies the height
  float rate = 1.0f;   // tessellation-rate multiplier (`-s` w)
};

// Height at a point of a displaced triangle: material id, interpolated texcoords (u, v, w) and
// the undisplaced position and unit normal. The renderer passes a texture lookup.
using HeightFunction =
    std::function<float(uint32_t materialId, const Vec3f& uvw, const Vec3f& P, const Vec3f& N)>;

struct DisplacementStats {
  int segments = 0;               // N used (0 = nothing displaced)
  size_t trianglesDisplaced = 0;  // input triangles that were subdivided
  bool capped = false;
};

// `perMaterial` is indexed by TriangleMesh::materialIds (missing entries = not displaced).
// Returns the new mesh (unaffected triangles copied unchanged, with their material and face ids).
TriangleMesh displaceMesh(const TriangleMesh& mesh,
                          const std::vector<MaterialDisplacement>& perMaterial,
                          const HeightFunction& height, Diagnostics& diagnostics,
                          size_t maxTriangles = kDisplacementDefaultMaxTriangles,
                          DisplacementStats* stats = nullptr);

// Segments per edge for a rate multiplier (before the triangle cap).
int displacementSegments(float rate);

}  // namespace illum
