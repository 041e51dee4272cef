// Memory layout of a large mesh for rendering: its vertices and triangles put in the order of a
// Morton (Z-order) curve through the vertices, so that surface points near each other in space
// are near each other in memory.
//
// A scan or an exported mesh often lists its vertices and faces in an order unrelated to where
// they are (the Armadillo's subdivided faces come in four interleaved sweeps). Every hit then
// fetches its triangle's indices, material and vertices from cache lines no neighbouring hit
// shares, and Embree's BVH build reads three scattered vertices per triangle. Ordered, a
// 1.4-million-triangle mesh builds its BVH and renders faster (bench/README, "Mesh layout").
#pragma once

#include <cstddef>

#include "scene/model.h"

namespace illum {

// Below this the arrays fit the caches anyway; smaller meshes keep the file's order (and so
// exactly the images they had before).
inline constexpr size_t kLayoutMinTriangles = size_t(1) << 17;

// Reorders `mesh` when it has at least `minTriangles` triangles: positions (and vertex colours)
// by the Morton code of the position in the mesh's bounds, triangles by the first of their
// vertices in that order (stable, so ties keep the file's order). Each triangle keeps its
// corners in their order (so its winding) and every per-triangle array moves with it; normals
// and texture coordinates stay where they are. A pure function of the mesh: the same mesh
// always gets the same order, whatever the thread count. Returns whether it reordered.
bool orderForLocality(TriangleMesh& mesh, size_t minTriangles = kLayoutMinTriangles);

}  // namespace illum
