#include <fmt/format.h>

#include <chrono>
#include <ctime>
#include <iostream>

#include "app/cli.h"
#include "app/commands.h"
#include "app/output_checks.h"
#include "app/read_roots.h"
#include "app/scene_setup.h"
#include "core/version.h"
#include "film/exr_io.h"
#include "imaging/imaging.h"
#include "integrators/renderer.h"

namespace illum {

namespace {

// A description from the scene file alone (load error, exit 2) and then with the command
// line's overrides (usage error, exit 1), so the user learns whose mistake it is.
int describe(const std::string& scene, const std::vector<std::string>& sets,
             SceneDescription& out) {
  try {
    out = loadSceneDescription(scene, {});
  } catch (const SceneFileError& e) {
    std::cerr << "illum: error: " << e.what() << '\n';
    return kExitLoad;
  }
  if (sets.empty()) return kExitOk;
  try {
    out = loadSceneDescription(scene, sets);
  } catch (const std::exception& e) {
    std::cerr << "illum: error: in --set/shorthand options: " << e.what() << '\n';
    return kExitUsage;
  }
  return kExitOk;
}

std::string isoTime() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y:%m:%d %H:%M:%S", std::gmtime(&t));
  return buf;
}

}  // namespace

int runRender(const RenderOptions& opt) {
  PreparedScene scene;
  if (int rc = describe(opt.scene, opt.sets, scene.description)) return rc;
  SceneDescription& d = scene.description;

  std::filesystem::path output = !opt.output.empty() ? std::filesystem::path(opt.output)
                                 : !d.output.file.empty()
                                     ? d.output.file
                                     : std::filesystem::path(d.objPath.stem().string() + ".exr");
  // --preview wins; else the scene's output.preview, moved next to -o's file (same name as the
  // EXR, the preview's extension) when -o redirected the output.
  std::filesystem::path preview =
      !opt.preview.empty() ? std::filesystem::path(opt.preview) : d.output.preview;
  if (opt.preview.empty() && !opt.output.empty() && !d.output.preview.empty())
    preview = std::filesystem::path(opt.output).replace_extension(d.output.preview.extension());
  // Outputs a scene file names stay inside its folder or the current directory (SECURITY).
  if (!opt.allowOutside && !d.sceneFile.empty()) {
    const auto sceneDir = d.sceneFile.parent_path();
    const bool previewFromScene = opt.preview.empty() && opt.output.empty();
    for (const std::string& problem :
         {opt.output.empty() ? sceneOutputOutside(output, sceneDir, "file") : std::string(),
          previewFromScene ? sceneOutputOutside(preview, sceneDir, "preview") : std::string()})
      if (!problem.empty()) {
        std::cerr << "illum: error: " << problem << '\n';
        return kExitWrite;
      }
  }
  // Output problems are found before any work is done (exit 4).
  for (const std::string& problem : {outputsConflict(output, preview), outputNotWritable(output),
                                     preview.empty() ? std::string() : outputNotWritable(preview)})
    if (!problem.empty()) {
      std::cerr << "illum: error: " << problem << '\n';
      return kExitWrite;
    }
  Diagnostics diagnostics;
  LoadOptions load;
  for (const auto& p : opt.searchPaths) load.searchPaths.emplace_back(p);
  // Reads stay inside the scene's folders unless the user says otherwise (README, Security).
  if (!opt.allowOutside) {
    if (std::string problem = sceneObjOutside(d, opt.searchPaths); !problem.empty()) {
      std::cerr << "illum: error: " << problem << '\n';
      return kExitLoad;
    }
    load.allowedRoots = sceneReadRoots(d, opt.searchPaths);
  }
  load.threads = d.render.threads;
  // Rendering needs only the triangle mesh: the OBJ's own copies of the bulk data (the per-face
  // and per-corner records and the vertex lists) go while the mesh is built, before the BVH.
  load.releaseObjBulkData = true;
  try {
    loadPreparedScene(scene, load, diagnostics);
  } catch (const LoadError& e) {
    diagnostics.print(std::cerr);
    std::cerr << "illum: error: " << e.what() << '\n';
    return kExitLoad;
  }
  try {
    buildRender(scene, diagnostics);
  } catch (const LoadError& e) {
    diagnostics.print(std::cerr);
    std::cerr << "illum: error: " << e.what() << '\n';
    return kExitLoad;
  } catch (const std::exception& e) {
    diagnostics.print(std::cerr);
    std::cerr << "illum: error: cannot build the scene: " << e.what() << '\n';
    return kExitRender;
  }
  diagnostics.print(std::cerr);
  const size_t loadWarnings = diagnostics.warningCount();
  const size_t loadDiagnostics = diagnostics.all().size();
  if (opt.strict && loadWarnings > 0) {
    std::cerr << fmt::format("illum: error: {} warning(s) and --strict: not rendering\n",
                             loadWarnings);
    return kExitLoad;
  }

  const RenderDesc& r = d.render;
  if (!opt.quiet)
    std::cerr << fmt::format(
        "illum {}: {} triangles, {} materials, {} lights; {}x{}, {} spp, max depth {}, seed {}; "
        "load {:.2f} s, build {:.2f} s\n",
        ILLUM_VERSION, scene.model.mesh.triangleCount(), scene.model.materials.size(),
        scene.renderScene->lights.size(), r.width, r.height, r.spp, r.maxDepth, r.seed,
        scene.loadSeconds, scene.buildSeconds);

  const RenderSettings settings = renderSettings(r);
  RenderProgress progress;
  progress.samplesTotal = uint64_t(r.width) * uint64_t(r.height) * uint64_t(r.spp);
  RenderStats stats;
  ImageRGBA image;
  try {
    ProgressReporter reporter(opt.quiet ? ProgressMode::None : opt.progress, &progress.samplesDone,
                              progress.samplesTotal);
    image = renderImage(*scene.renderScene, settings, &progress, &stats);
    reporter.finish();
  } catch (const std::exception& e) {
    std::cerr << "illum: error: render failed: " << e.what() << '\n';
    return kExitRender;
  }
  if (stats.invalidSamples)
    diagnostics.warn(
        fmt::format("{} samples had NaN/Inf radiance and were dropped", stats.invalidSamples),
        "invalid-samples");

  ExrMetadata meta;
  meta.renderTimeSeconds = float(stats.seconds);
  meta.samplesPerPixel = r.spp;
  meta.strings["software"] = std::string("illum ") + ILLUM_VERSION;
  meta.strings["capDate"] = isoTime();
  meta.strings["illum/version"] = ILLUM_VERSION;
  meta.strings["illum/commandLine"] = opt.commandLine;
  meta.strings["illum/scene"] = d.sceneFile.empty() ? d.objPath.string() : d.sceneFile.string();
  meta.strings["illum/obj"] = d.objPath.string();
  meta.strings["illum/seed"] = std::to_string(r.seed);
  meta.strings["illum/spp"] = std::to_string(r.spp);
  meta.strings["illum/maxDepth"] = std::to_string(r.maxDepth);
  meta.strings["illum/threads"] = std::to_string(stats.threads);
  meta.strings["illum/policy"] = kPolicyName;
  try {
    // Named without loading OpenColorIO when the config states it plainly (imaging/imaging.h).
    const ColorConfigIdentity& cc = colorConfigIdentity();
    meta.strings["illum/workingColorSpace"] = cc.workingSpace;
    meta.strings["illum/ocioConfig"] = cc.source;
  } catch (const std::exception& e) {
    std::cerr << "illum: error: " << e.what() << '\n';
    return kExitWrite;
  }
  meta.strings["illum/environment"] = scene.environmentSummary;
  meta.strings["illum/complete"] = "true";
  meta.strings["illum/renderSeconds"] = fmt::format("{:.3f}", stats.seconds);
  ExrWriteOptions wopt;
  wopt.half = opt.half;
  const OutputLock lock(output);  // the EXR and its preview are written as a pair
  if (std::string err = writeExr(output, image, meta, wopt); !err.empty()) {
    std::cerr << "illum: error: " << err << '\n';
    return kExitWrite;
  }
  if (!preview.empty()) {
    // The preview shows the render as it is, environment included: its RGB is not premultiplied
    // over black (dissolve lets the environment through; the matte's alpha is a shadow), so
    // writing alpha would make viewers cut or un-premultiply it.
    PreviewRequest previewRequest;
    previewRequest.alpha = false;
    if (std::string err = writePreviewImage(preview, image, previewRequest); !err.empty()) {
      std::cerr << "illum: error: " << err << '\n';
      return kExitWrite;
    }
  }
  if (!opt.quiet) {
    std::cerr << fmt::format(
        "wrote {}{}; render {:.2f} s, {:.2f} Msamples/s on {} threads\n", output.string(),
        preview.empty() ? "" : " and " + preview.string(), stats.seconds,
        stats.seconds > 0 ? double(stats.samples) / stats.seconds * 1e-6 : 0, stats.threads);
  }
  if (diagnostics.warningCount() > loadWarnings) {
    auto all = diagnostics.all();
    for (size_t i = loadDiagnostics; i < all.size(); ++i)
      std::cerr << Diagnostics::format(all[i]) << '\n';
    if (opt.strict) return kExitLoad;
  }
  return kExitOk;
}

}  // namespace illum
