// The folders a scene may read from (README, Security): the scene file's folder, the OBJ's
// folder, the current directory and the --search-path directories, each with everything below.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "scene/scene_description.h"

namespace illum {

std::vector<std::filesystem::path> sceneReadRoots(const SceneDescription& scene,
                                                  const std::vector<std::string>& searchPaths);

// Why a scene file's `obj` may not be read ("" when it may): it must lie inside the scene
// file's folder, the current directory or a --search-path directory.
std::string sceneObjOutside(const SceneDescription& scene,
                            const std::vector<std::string>& searchPaths);

}  // namespace illum
