#include "app/read_roots.h"

#include <fmt/format.h>

#include "app/output_checks.h"

namespace illum {

namespace fs = std::filesystem;

namespace {
fs::path folderOf(const fs::path& file) {
  return file.has_parent_path() ? file.parent_path() : fs::path(".");
}
}  // namespace

std::vector<fs::path> sceneReadRoots(const SceneDescription& scene,
                                     const std::vector<std::string>& searchPaths) {
  std::vector<fs::path> roots = {folderOf(scene.objPath), fs::current_path()};
  if (!scene.sceneFile.empty()) roots.push_back(folderOf(scene.sceneFile));
  for (const std::string& p : searchPaths) roots.emplace_back(p);
  return roots;
}

std::string sceneObjOutside(const SceneDescription& scene,
                            const std::vector<std::string>& searchPaths) {
  if (scene.sceneFile.empty()) return "";  // the user named the OBJ
  if (pathInside(scene.objPath, folderOf(scene.sceneFile)) ||
      pathInside(scene.objPath, fs::current_path()))
    return "";
  for (const std::string& p : searchPaths)
    if (pathInside(scene.objPath, p)) return "";
  return fmt::format(
      "{}: its obj {} lies outside the scene file's folder, the current directory and the "
      "--search-path directories: refused (--allow-outside lifts this)",
      scene.sceneFile.string(), scene.objPath.string());
}

}  // namespace illum
