// A whole load of a generated scene folder: the input's files (fuzz_support.h; the first is
// main.obj, others may be MTL, .rfl, called OBJs or a scene.toml) are written into a private
// folder, and the loader runs as `illum render` runs it: the scene file (when there is one)
// or the bare OBJ, then loadModel confined to that folder, the range check and the auto view.
#include <stdexcept>

#include "fuzz_support.h"
#include "scene/auto_view.h"
#include "scene/model.h"
#include "scene/scene_description.h"
#include "scene/supported_range.h"

namespace illum::fuzz {

int fuzzSceneFolder(const uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const auto files = splitFiles(input, "main.obj");
  const auto main = privateFolder().write(files);
  std::filesystem::path entry = main;
  for (const InputFile& f : files)
    if (f.name == "scene.toml") entry = privateFolder().path() / f.name;

  SceneDescription description;
  try {
    description = loadSceneDescription(entry, {});
  } catch (const SceneFileError&) {
    return 0;
  }
  LoadOptions options;
  options.threads = 1;
  options.allowedRoots = {privateFolder().path()};
  options.releaseObjBulkData = true;
  Diagnostics diagnostics;
  Model model;
  try {
    model = loadModel(description.objPath, options, diagnostics);
  } catch (const LoadError&) {
    return 0;
  }
  const TriangleMesh& mesh = model.mesh;
  if (mesh.indices.size() % 3 != 0 || mesh.materialIds.size() != mesh.triangleCount())
    propertyFailed("the mesh has three indices and one material per triangle");
  for (uint32_t i : mesh.indices)
    if (i >= mesh.positions.size()) propertyFailed("mesh indices are in range");
  for (uint32_t m : mesh.materialIds)
    if (m >= model.materials.size()) propertyFailed("mesh material ids are in range");
  for (int32_t n : mesh.normalIndices)
    if (n >= int32_t(mesh.normals.size())) propertyFailed("mesh normal indices are in range");
  for (int32_t t : mesh.texcoordIndices)
    if (t >= int32_t(mesh.texcoords.size())) propertyFailed("mesh texcoord indices are in range");
  if (!checkGeometryRange(mesh.positions) && mesh.triangleCount() > 0)
    (void)chooseAutoView(mesh, model.bounds, description.camera);
  std::vector<std::string> printed;
  for (const Diagnostic& d : diagnostics.all()) printed.push_back(Diagnostics::format(d));
  return 0;
}

}  // namespace illum::fuzz

ILLUM_FUZZ_TARGET(fuzzSceneFolder)
