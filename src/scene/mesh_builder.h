// ObjData -> TriangleMesh (scene/model.h): triangulation, smoothing-group normals, vertex
// colours (obj-mtl-spec.md §1.5, §1.9, §4.7; DESIGN.md §11).
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"
#include "scene/model.h"
#include "scene/obj_data.h"

namespace illum {

struct MeshBuildOptions {
  // ObjData::materialNames index -> Model::materials index; faces with no material (-1) or an
  // index beyond this table get material 0.
  std::vector<uint32_t> materialMap;
  bool srgbVertexColors = true;  // §4.7: 0..1 colours are sRGB-encoded by default
  // Receives how many faces were turned to follow their normals (may be null).
  size_t* windingFlips = nullptr;
};

// Faces (not points or lines) become triangles. `bounds` receives the bounds of the positions
// referenced by faces.
TriangleMesh buildTriangleMesh(const ObjData& obj, const MeshBuildOptions& options,
                               Bounds3f* bounds = nullptr);

// Frees the vertex, face and corner lists of an ObjData (everything the triangle mesh has
// copied or consumed); names, groups, libraries and kept statements stay.
void releaseObjBulkData(ObjData& obj);

// The same mesh as buildTriangleMesh, leaving `obj` as releaseObjBulkData does; on the way the
// memory of the faces and corners already triangulated goes back to the kernel and the
// positions and texture coordinates move into the mesh, so the build never holds the OBJ's
// bulk data and the mesh both in full.
TriangleMesh buildTriangleMeshReleasing(ObjData& obj, const MeshBuildOptions& options,
                                        Bounds3f* bounds = nullptr);

// What buildTriangleMesh would make of the faces, without making it: faces and triangles in all,
// triangles per material (index = MeshBuildOptions::materialMap's values, `materialCount`
// entries; the same fallback to 0) and those without texture coordinates. Covers the stored
// faces and the counted ones (ObjData::counted). `bounds` as buildTriangleMesh's.
struct FaceTotals {
  size_t faces = 0, triangles = 0;
  std::vector<size_t> trianglesPerMaterial;
  std::vector<size_t> untexturedTrianglesPerMaterial;
};
FaceTotals countFaces(const ObjData& obj, const MeshBuildOptions& options, size_t materialCount,
                      Bounds3f* bounds = nullptr);

}  // namespace illum
