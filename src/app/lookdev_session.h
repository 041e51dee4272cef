// What `illum lookdev` renders (app/commands.h LookdevOptions): the cells of a contact sheet
// (materials, or the values of one or two sweeps), the stage and render settings, one cell's
// render, and the sheet's files. Shared by the one-shot sheet, the turntable and the live
// modes (app/lookdev_live.cpp).
#pragma once

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "app/commands.h"
#include "film/exr_io.h"
#include "integrators/renderer.h"
#include "lookdev/contact_sheet.h"
#include "lookdev/lookdev_stage.h"
#include "lookdev/material_library.h"

namespace illum {

struct LookdevCell {
  std::string label;  // the material's name, or the sweep values ("Ns=200")
  MtlMaterial material;
};

struct LookdevPlan {
  std::vector<LookdevCell> cells;
  int columns = 0;  // sheet columns (a two-sweep grid has one per value of the first)
};

// The cells for the options; "" or a usage/load error message.
std::string planCells(const LookdevOptions& options, const MaterialLibrary& library,
                      Diagnostics& diagnostics, LookdevPlan& plan);

// The material `name` of `library` (its first when `name` is empty), or null with why in
// `error`: the one-shot sheet's message, which the live modes give too.
const MtlMaterial* findMaterial(const MaterialLibrary& library, const std::string& name,
                                std::string* error);

// The stage from the options; "" or a usage error.
std::string stageOptions(const LookdevOptions& options, StageOptions& stage);
RenderSettings lookdevSettings(const LookdevOptions& options);
// Builds the stage; null (after printing the error) when it cannot be built (exit 2).
std::unique_ptr<LookdevStage> buildStage(const StageOptions& stage);

// One cell: the film resolved with the materialid plane (for displayComposite). `end`
// limits the samples (0: all); stops early when `stop` is raised. `threads`, when given, gets
// the renderer's thread count.
FilmImage renderCell(const LookdevStage& stage, const RenderSettings& settings,
                     RenderProgress* progress, const std::atomic<bool>* stop = nullptr,
                     int* threads = nullptr);

// The label lines of a cell: its name, the illum model (and the interpretation), key values.
std::vector<std::string> cellLabel(const LookdevCell& cell, const LookdevStage& stage);

// The metadata every lookdev EXR carries.
ExrMetadata lookdevMetadata(const LookdevOptions& options, const LookdevStage& stage,
                            double seconds);

// Writes the sheet EXR (parts) and its PNG; "" or a message.
std::string writeSheet(const std::filesystem::path& exr, const std::filesystem::path& png,
                       const std::vector<SheetCell>& cells, const SheetLayout& layout,
                       const ExrMetadata& metadata, std::string* textError);

// "out/tt.exr", 3 -> "out/tt.0003.exr".
std::filesystem::path frameFile(const std::filesystem::path& file, int frame);

}  // namespace illum
