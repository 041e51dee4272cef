// illum lookdev (issue #10): a contact sheet of materials, sweeps or a turntable on the
// lookdev stage; --watch and --serve hand over to app/lookdev_live.cpp.
#include <fmt/format.h>

#include <chrono>
#include <iostream>

#include "app/cli.h"
#include "app/commands.h"
#include "app/json_stderr.h"
#include "app/lookdev_live.h"
#include "app/lookdev_session.h"
#include "app/output_checks.h"
#include "app/progress.h"
#include "app/scene_setup.h"
#include "core/version.h"

namespace illum {

namespace fs = std::filesystem;

namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int runLookdev(const LookdevOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  StageOptions stageOpt;
  if (opt.maxUpdates > 0 && !opt.watch && opt.serve < 0) {
    std::cerr << "illum lookdev: error: --max-updates counts the renders of --watch or --serve\n";
    return kExitUsage;
  }
  if (std::string e = stageOptions(opt, stageOpt); !e.empty()) {
    std::cerr << "illum lookdev: error: " << e << '\n';
    return kExitUsage;
  }
  const fs::path output = !opt.output.empty()
                              ? fs::path(opt.output)
                              : fs::path(fs::path(opt.library).stem().string() + "-lookdev.exr");
  const fs::path preview =
      !opt.preview.empty() ? fs::path(opt.preview) : fs::path(output).replace_extension(".png");
  if (lowerExtension(output) != ".exr") {
    std::cerr << "illum lookdev: error: -o " << output.string()
              << ": the sheet is an EXR (.exr, scene-linear, one part per cell); its display "
                 "image is --preview\n";
    return kExitUsage;
  }
  if (std::string problem = previewFormatProblem(preview, "--preview"); !problem.empty()) {
    std::cerr << "illum lookdev: error: " << problem << '\n';
    return kExitUsage;
  }
  for (const std::string& problem :
       {outputsConflict(output, preview), outputNotWritable(output), outputNotWritable(preview)})
    if (!problem.empty()) {
      std::cerr << "illum lookdev: error: " << printable(problem) << '\n';
      return kExitWrite;
    }

  LoadOptions load;
  for (const auto& p : opt.searchPaths) load.searchPaths.emplace_back(p);
  if (!opt.allowOutside) {
    load.allowedRoots.push_back(fs::absolute(fs::path(opt.library)).parent_path());
    load.allowedRoots.push_back(fs::current_path());
    for (const auto& p : opt.searchPaths) load.allowedRoots.push_back(fs::absolute(p));
  }
  // Outputs never replace an input: the library, its textures, the environment map (a preview
  // named as a texture made --watch reload itself without end). The library is read once here
  // for its maps; what is wrong with it is reported where it is loaded below.
  {
    std::vector<NamedInput> inputs{{opt.library, "the material library"},
                                   {opt.env, "the environment map"}};
    try {
      Diagnostics ignored;
      MaterialLibrary lib = loadMaterialLibrary(opt.library, load, ignored);
      addTextureInputs(lib.library.materials, inputs);
    } catch (const LoadError&) {
    }
    std::vector<std::pair<std::string, fs::path>> outputs;
    for (int frame = 0; frame < std::max(1, opt.turntable); ++frame) {
      outputs.emplace_back("-o", opt.turntable > 0 ? frameFile(output, frame + 1) : output);
      outputs.emplace_back("--preview",
                           opt.turntable > 0 ? frameFile(preview, frame + 1) : preview);
    }
    if (std::string problem = outputOverInput(outputs, inputs); !problem.empty()) {
      std::cerr << "illum lookdev: error: " << printable(problem) << '\n';
      return kExitUsage;
    }
  }
  if (opt.watch || opt.serve >= 0) {
    stageOpt.fastTextureConversion = true;  // each saved map is converted while the artist waits
    return runLookdevLive(opt, stageOpt, load, output, preview);
  }

  Diagnostics diagnostics;
  MaterialLibrary library;
  LookdevPlan plan;
  try {
    library = loadMaterialLibrary(opt.library, load, diagnostics);
  } catch (const LoadError& e) {
    printDiagnostics(diagnostics);
    std::cerr << "illum lookdev: error: " << printable(e.what()) << '\n';
    return kExitLoad;
  }
  if (std::string e = planCells(opt, library, diagnostics, plan); !e.empty()) {
    printDiagnostics(diagnostics);
    std::cerr << "illum lookdev: error: " << e << '\n';
    return e.rfind("--sweep", 0) == 0 ? kExitUsage : kExitLoad;
  }
  // A sheet keeps every cell's images until it is written (about 110 bytes a pixel in all): a
  // 300 x 300 sweep of 16x16 cells took 15 GB and 3 minutes, for 90,000 EXR parts.
  constexpr size_t kMaxSheetCells = 4096;
  constexpr uint64_t kMaxSheetPixels = uint64_t(1) << 25;
  const uint64_t sheetPixels =
      uint64_t(plan.cells.size()) * uint64_t(opt.width) * uint64_t(opt.height);
  if (plan.cells.size() > kMaxSheetCells || sheetPixels > kMaxSheetPixels) {
    printDiagnostics(diagnostics);
    std::cerr << fmt::format(
        "illum lookdev: error: {} cell(s) of {}x{} ({} pixels) is more than a sheet holds (at most "
        "{} cells and {} pixels): choose fewer with --material, split the --sweep values, or "
        "lower --res\n",
        plan.cells.size(), opt.width, opt.height, sheetPixels, kMaxSheetCells, kMaxSheetPixels);
    return kExitUsage;
  }
  const std::unique_ptr<LookdevStage> stage = buildStage(stageOpt);
  if (!stage) return kExitLoad;
  const double setupSeconds = since(t0);
  // One pass per cell: nothing is written between passes here (--watch's passes are its
  // refinements), and a pass of many samples per pixel fills its batches with a few pixels'
  // samples, cheaper per sample than the progressive 1- and 8-spp passes. The same pixels.
  RenderSettings settings = lookdevSettings(opt);
  settings.passSpp = settings.spp;
  const int frames = std::max(1, opt.turntable);
  const SheetLayout layout =
      layoutSheet(plan.cells.size(), opt.width, opt.height, plan.columns, opt.noLabels ? 0 : 3);
  if (!opt.quiet && jsonStderr()) {
    // (--progress json: render's "start" event, with what a sheet adds.)
    Json e = Json::object();
    e["event"] = "start";
    e["command"] = "lookdev";
    e["version"] = ILLUM_VERSION;
    e["library"] = opt.library;
    Json labels = Json::array();
    for (const LookdevCell& c : plan.cells) labels.push(c.label);
    e["cells"] = labels;
    e["columns"] = layout.columns;
    e["width"] = opt.width;
    e["height"] = opt.height;
    e["spp"] = opt.spp;
    e["seed"] = uint64_t(settings.seed);
    e["frames"] = frames;
    e["ball"] = ballShapeName(stageOpt.geometry.shape);
    e["environment"] = stage->environmentSummary();
    e["setup_seconds"] = setupSeconds;
    emitEvent(e);
  } else if (!opt.quiet) {
    std::cerr << fmt::format(
        "illum lookdev: {} cell(s) of {}x{}, {} spp{}, {}; {}; setup {:.2f} s\n", plan.cells.size(),
        opt.width, opt.height, opt.spp,
        opt.turntable > 0 ? fmt::format(", {} turntable frames", frames) : "",
        ballShapeName(stageOpt.geometry.shape), stage->environmentSummary(), setupSeconds);
  }

  RenderProgress progress;
  progress.samplesTotal = uint64_t(opt.width) * uint64_t(opt.height) * uint64_t(opt.spp) *
                          plan.cells.size() * uint64_t(frames);
  std::string textError;
  int rc = kExitOk;
  int threads = 0;
  std::vector<std::string> written;
  double renderSeconds = 0;  // the cells' renders, without the writes
  {
    ProgressReporter reporter(opt.quiet ? ProgressMode::None : opt.progress, &progress.samplesDone,
                              progress.samplesTotal);
    for (int frame = 0; frame < frames && rc == kExitOk; ++frame) {
      if (opt.turntable > 0)
        stage->setEnvironmentRotation(opt.envRotation + 360.0f * float(frame) / float(frames));
      std::vector<SheetCell> cells;
      std::vector<std::string> names;
      const auto tf = std::chrono::steady_clock::now();
      for (const LookdevCell& c : plan.cells) {
        Diagnostics cellDiagnostics;
        stage->setMaterial(c.material, cellDiagnostics, false, library.path.string());
        if (frame == 0) diagnostics.addAll(cellDiagnostics);
        const auto tc = std::chrono::steady_clock::now();
        const FilmImage image = renderCell(*stage, settings, &progress, nullptr, &threads);
        renderSeconds += since(tc);
        SheetCell cell;
        cell.name = cellPartName(c.label, names);
        cell.lines = cellLabel(c, *stage);
        cell.render = image.rgba;
        cell.display = displayComposite(image);
        cells.push_back(std::move(cell));
      }
      const bool turntable = opt.turntable > 0;
      ExrMetadata meta = lookdevMetadata(opt, *stage, since(tf));
      if (turntable) meta.strings["illum/frame"] = fmt::format("{} of {}", frame + 1, frames);
      const fs::path exr = turntable ? frameFile(output, frame + 1) : output;
      const fs::path png = turntable ? frameFile(preview, frame + 1) : preview;
      if (std::string err = writeSheet(exr, png, cells, layout, meta, &textError); !err.empty()) {
        std::cerr << "illum lookdev: error: " << err << '\n';
        rc = kExitWrite;
      } else {
        written.push_back(exr.string());
        written.push_back(png.string());
      }
    }
    reporter.finish();
  }
  printDiagnostics(diagnostics);
  if (!textError.empty())
    std::cerr << "illum lookdev: warning: labels left blank: " << textError << '\n';
  if (rc == kExitOk && !opt.quiet && jsonStderr()) {
    Json e = Json::object();
    e["event"] = "summary";
    Json files = Json::array();
    for (const std::string& f : written) files.push(f);
    e["wrote"] = files;
    e["render_seconds"] = renderSeconds;
    const uint64_t samples = progress.samplesDone.load();
    e["samples"] = samples;
    e["samples_per_second"] = renderSeconds > 0 ? double(samples) / renderSeconds : 0.0;
    e["threads"] = threads;
    e["warnings"] = uint64_t(diagnostics.warningCount() + (textError.empty() ? 0 : 1));
    emitEvent(e);
  } else if (rc == kExitOk && !opt.quiet)
    std::cerr << fmt::format(
        "wrote {} and {}{}; {:.2f} s\n",
        opt.turntable > 0 ? frameFile(output, 1).string() + " ..." : output.string(),
        opt.turntable > 0 ? frameFile(preview, 1).string() + " ..." : preview.string(), "",
        since(t0));
  return rc;
}

}  // namespace illum
