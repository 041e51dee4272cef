// The normalised model the renderer consumes: an OBJ with its MTL libraries loaded, materials
// resolved, texture paths searched, and polygons triangulated with normals generated.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "core/math.h"
#include "scene/freeform_surfaces.h"
#include "scene/mtl_data.h"
#include "scene/obj_data.h"

namespace illum {

// Triangles over shared positions; OBJ's independent index streams are kept per corner
// (DESIGN.md §11: no per-corner vertex copies).
struct TriangleMesh {
  std::vector<Vec3f> positions;          // = ObjData::positions
  std::vector<Vec3f> normals;            // unit length: given `vn` first, then generated ones
  std::vector<Vec3f> texcoords;          // = ObjData::texcoords (u, v, w), v up
  std::vector<Vec3f> vertexColors;       // per position, linear RGB; empty when the file has none
  std::vector<uint32_t> indices;         // 3 per triangle, into positions
  std::vector<int32_t> normalIndices;    // 3 per triangle, into normals; -1 = faceted
  std::vector<int32_t> texcoordIndices;  // 3 per triangle, into texcoords; -1 = face has no vt
  std::vector<uint32_t> materialIds;     // per triangle, into Model::materials
  std::vector<uint32_t> faceIds;         // per triangle, into ObjData::faces
  // Per triangle, into objectNames: the face's `o` name, else its `g` names (the objectid AOV).
  std::vector<uint32_t> objectIds;
  std::vector<std::string> objectNames;  // [0] = "(none)": no `o` and only the default group

  size_t triangleCount() const { return indices.size() / 3; }
};

struct LoadOptions {
  std::vector<std::filesystem::path> searchPaths;  // --search-path, after MTL and OBJ dirs
  // MTL, texture and spectral files are read only inside these folder trees (empty: anywhere;
  // the commands fill it unless --allow-outside, see README's Security).
  std::vector<std::filesystem::path> allowedRoots;
  int threads = 0;  // 0 = all cores; the result never depends on it
  // false: no TriangleMesh (Model::mesh stays empty) and the OBJ's plain faces are only counted
  // (ObjParseOptions::storeFaces): for reports that need counts and bounds, not geometry.
  bool buildMesh = true;
  // Without the mesh: keep plain triangles' position indices for the auto view
  // (ObjParseOptions::recordCountedTriangles).
  bool recordCountedTriangles = false;
  // true: Model::obj keeps no vertex, face or corner lists (releaseObjBulkData in
  // scene/mesh_builder.h); they are released while the mesh is built, which then never holds
  // them and the mesh both in full. For callers that need only the mesh (a render).
  bool releaseObjBulkData = false;
  // Also load `<OBJ name without extension>.mtl` beside the OBJ when it exists, after the
  // mtllib libraries, as Blender 3.4's importer does (the `blender` policy; obj-mtl-spec.md
  // §4.6, not the spec).
  bool implicitLibrary = false;
};

// Thrown only when the main OBJ itself cannot be read or has a vertex beyond the supported
// range (exit code 2). Everything else (missing MTL, texture, bad lines) is a warning in
// Diagnostics.
struct LoadError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Model {
  std::filesystem::path objPath;
  ObjData obj;
  std::vector<MtlLibrary> libraries;  // in mtllib order; a library that failed to load is absent
  // Each library reference as the loader took it: an `mtllib` whose whole remainder names one
  // file is one reference (obj-mtl-spec.md §4.10), else one per name. `path` is the library it
  // loaded (MtlLibrary::path; "" when none was).
  struct LibraryUse {
    std::string name;  // as written
    SourceLoc loc;
    std::string path;
  };
  std::vector<LibraryUse> libraryUses;
  // Materials used by the mesh, index = TriangleMesh::materialIds. Index 0 is always the default
  // white material (faces before any usemtl, unknown names), named "(default)".
  std::vector<MtlMaterial> materials;
  // Per materials index, the MTL file it was read from (an index into `libraries`, -1 for the
  // default material or none): libraryPathOf's answer without a search per material.
  std::vector<int32_t> materialLibrary;
  TriangleMesh mesh;  // empty when loaded with LoadOptions::buildMesh = false
  Bounds3f bounds;    // of the positions referenced by faces
  // Faces and the triangles they become, in all and per Model::materials index (those without
  // vt too), whether or not the mesh was built.
  size_t faceCount = 0, triangleCount = 0;
  FreeFormResult freeForm;  // the `surf` elements tessellated into faces (included above)
  std::vector<size_t> trianglesPerMaterial, untexturedTrianglesPerMaterial;
};

// The materials illum info lists: every one but the default, which counts only when some face
// uses it (render's summary says the same number).
inline size_t listedMaterialCount(const Model& model) {
  const bool defaultUsed = !model.trianglesPerMaterial.empty() && model.trianglesPerMaterial[0] > 0;
  return model.materials.empty() ? 0 : model.materials.size() - (defaultUsed ? 0 : 1);
}

// The MTL file a material of the model was read from: the first library that defines its name
// (the one used, obj-mtl-spec.md §1.10); "" for the default material.
std::string libraryPathOf(const Model& model, const MtlMaterial& material);

// Finds the texture and spectral files of a library read on its own (no OBJ: illum lookdev)
// relative to its own folder, then options.searchPaths, as loadModel does; one warning per
// missing file.
void resolveMtlAssets(MtlLibrary& library, const LoadOptions& options, Diagnostics& diagnostics);

Model loadModel(const std::filesystem::path& objPath, const LoadOptions& options,
                Diagnostics& diagnostics);

}  // namespace illum
