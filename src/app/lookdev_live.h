// illum lookdev --watch / --serve (issue #10): one material rendered progressively, the EXR
// and PNG rewritten after every pass, restarted from the first pass when the MTL, its textures
// or the environment change on disk; --serve also shows it on a page (app/lookdev_page.h).
#pragma once

#include <filesystem>

#include "app/commands.h"
#include "lookdev/lookdev_stage.h"
#include "scene/model.h"

namespace illum {

int runLookdevLive(const LookdevOptions& options, const StageOptions& stage,
                   const LoadOptions& load, const std::filesystem::path& output,
                   const std::filesystem::path& preview);

}  // namespace illum
