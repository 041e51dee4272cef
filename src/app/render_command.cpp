#include <fmt/format.h>

#include <cctype>
#include <chrono>
#include <csignal>
#include <ctime>
#include <iostream>
#include <optional>
#include <thread>

#include "app/cli.h"
#include "app/commands.h"
#include "app/host_name.h"
#include "app/json_stderr.h"
#include "app/output_checks.h"
#include "app/read_roots.h"
#include "app/render_parts.h"
#include "app/scene_setup.h"
#include "core/temp_files.h"
#include "core/version.h"
#include "film/checkpoint.h"
#include "film/exr_io.h"
#include "imaging/imaging.h"
#include "integrators/renderer.h"

namespace illum {

namespace {

// The render settings of the scene plus the command line's long-render options; usage errors
// go to `error`.
bool longRenderSettings(const RenderOptions& opt, const SceneDescription& d, RenderSettings& s,
                        std::string& error) {
  s = renderSettings(d.render);
  s.passSpp = opt.passSpp;
  if (!opt.crop.empty() && !opt.tile.empty()) {
    error = "--crop and --tile both choose the region: give one";
    return false;
  }
  if (!opt.crop.empty()) {
    if (opt.crop.size() != 4) {
      error = "--crop expects four numbers: X0 Y0 X1 Y1";
      return false;
    }
    const int b[4] = {opt.crop[0], opt.crop[1], opt.crop[2], opt.crop[3]};
    error = cropRegion(b, s.width, s.height, s.region);
  } else if (!opt.tile.empty()) {
    error = tileRegion(opt.tile, s.width, s.height, s.region);
  }
  if (!error.empty()) return false;
  if (!opt.samples.empty()) {
    uint32_t a = 0, b = 0;
    if (error = sampleRange(opt.samples, a, b); !error.empty()) return false;
    s.sampleBegin = a;
    s.spp = int(b);
  }
  s.clampIndirect = opt.clampIndirect;
  s.noiseThreshold = opt.noiseThreshold;
  if (opt.adaptiveMinSpp > 0 && !s.adaptive()) {
    error = "--adaptive-min-spp is the step of adaptive sampling: it needs --noise-threshold";
    return false;
  }
  if (s.adaptive()) {
    if (!opt.samples.empty()) {
      error =
          "--noise-threshold cannot be combined with --samples (pixels stop at different "
          "counts, so sample ranges would not add up)";
      return false;
    }
    s.adaptiveMinSpp = std::min(opt.adaptiveMinSpp > 0 ? opt.adaptiveMinSpp : 16, s.spp);
  }
  std::string aovs = opt.aovs;
  if (aovs.empty())
    for (const std::string& a : d.output.aovs) aovs += (aovs.empty() ? "" : ",") + a;
  if (std::string e = parseAovList(aovs, s.aovMask); !e.empty()) {
    error = (opt.aovs.empty() ? d.output.aovsAt.prefix() + "output.aovs: " : "--aov: ") + e;
    return false;
  }
  return true;
}

std::string idTable(const std::vector<std::string>& names, size_t first) {
  std::string s;
  for (size_t i = first; i < names.size(); ++i)
    s += fmt::format("{}{}={}", s.empty() ? "" : "; ", i - first + 1, names[i]);
  return s.empty() ? "(none)" : s;
}

const char* signalName(int sig) {
  switch (sig) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
    default:
      return "a signal";
  }
}

}  // namespace

int checkRenderOptions(const RenderOptions& opt, const SceneDescription& d, std::string& error,
                       RenderSettings* out) {
  RenderSettings settings;
  if (longRenderSettings(opt, d, out ? *out : settings, error)) return kExitOk;
  return opt.aovs.empty() && error.find("output.aovs: ") != std::string::npos ? kExitLoad
                                                                              : kExitUsage;
}

int loadSceneForRender(const RenderOptions& opt, const OutputPlan& outputs, bool build,
                       const char* who, PreparedScene& scene, Diagnostics& diagnostics) {
  const SceneDescription& d = scene.description;
  LoadOptions load;
  for (const auto& p : opt.searchPaths) {
    std::error_code ec;
    if (!std::filesystem::is_directory(p, ec))
      diagnostics.warn(
          fmt::format("--search-path {}: no such folder; nothing is found there", printable(p)),
          "search-path");
    load.searchPaths.emplace_back(p);
  }
  // Reads stay inside the scene's folders unless the user says otherwise (README, Security).
  if (!opt.allowOutside) {
    if (std::string problem = sceneObjOutside(d, opt.searchPaths); !problem.empty()) {
      std::cerr << who << ": error: " << printable(problem) << '\n';
      return kExitLoad;
    }
    load.allowedRoots = sceneReadRoots(d, opt.searchPaths);
  }
  load.threads = d.render.threads;
  // Rendering needs only the triangle mesh: the OBJ's own copies of the bulk data (the per-face
  // and per-corner records and the vertex lists) go while the mesh is built, before the BVH.
  load.releaseObjBulkData = true;
  try {
    if (d.lookdev.given)
      loadLookdevScene(scene, load, diagnostics);
    else
      loadPreparedScene(scene, load, diagnostics);
  } catch (const LoadError& e) {
    printDiagnostics(diagnostics);
    std::cerr << who << ": error: " << printable(e.what()) << '\n';
    return kExitLoad;
  }
  if (std::string empty = emptySceneReason(scene, diagnostics); !empty.empty()) {
    printDiagnostics(diagnostics);
    std::cerr << who << ": error: " << printable(empty) << '\n';
    return kExitLoad;
  }
  try {
    if (!scene.lookdev && build) buildRender(scene, diagnostics);
  } catch (const LoadError& e) {
    printDiagnostics(diagnostics);
    std::cerr << who << ": error: " << printable(e.what()) << '\n';
    return kExitLoad;
  } catch (const std::exception& e) {
    printDiagnostics(diagnostics);
    std::cerr << "illum: error: cannot build the scene: " << printable(e.what()) << '\n';
    return kExitRender;
  }
  // (Known only now: the libraries and textures the scene reads.)
  if (std::string problem = outputOverInput(
          {{outputs.outputFrom == "default" ? "the default output" : outputs.outputFrom,
            outputs.output},
           {outputs.previewFrom, outputs.preview},
           {"checkpoint", checkpointPath(outputs.output)}},
          sceneInputs(scene));
      !problem.empty()) {
    printDiagnostics(diagnostics);
    std::cerr << who << ": error: " << printable(problem) << '\n';
    return kExitUsage;
  }
  printDiagnostics(diagnostics);
  if (opt.strict && diagnostics.warningCount() > 0) {
    std::cerr << fmt::format("{}: error: {} warning(s) and --strict: not rendering\n", who,
                             diagnostics.warningCount());
    return kExitLoad;
  }
  return kExitOk;
}

int runRender(const RenderOptions& opt) {
  PreparedScene scene;
  if (int rc = describeScene(opt.scene, opt.sets, scene.description)) return rc;
  SceneDescription& d = scene.description;

  if (opt.noPreview && !opt.preview.empty()) {
    std::cerr << "illum: error: --preview and --no-preview contradict each other\n";
    return kExitUsage;
  }
  const OutputPlan outputs = planOutputs(opt.output, opt.preview, opt.noPreview, d);
  const std::filesystem::path output = outputs.output, preview = outputs.preview;
  const bool displayOutput = outputs.displayOutput;
  if (const OutputProblem p = checkOutputs(outputs, d, opt.allowOutside); p.exitCode != kExitOk) {
    std::cerr << "illum: error: " << printable(p.message) << '\n';
    return p.exitCode;
  }
  // The checkpoint beside the EXR too: a part, --write-every, --time-limit or an interrupt
  // writes it, and a finished part that could not write it was lost (exit 4 after the render).
  if (const std::string why = outputNotWritable(checkpointPath(output)); !why.empty()) {
    std::cerr << "illum: error: the checkpoint: " << printable(why) << '\n';
    return kExitWrite;
  }
  RenderSettings settings;
  if (std::string error; int rc = checkRenderOptions(opt, d, error, &settings)) {
    std::cerr << "illum: error: " << printable(error) << '\n';
    return rc;
  }
  if (std::string problem = checkColorConfig(displayOutput || !preview.empty()); !problem.empty()) {
    std::cerr << "illum: error: " << printable(problem) << '\n';
    return kExitUsage;
  }
  if (displayOutput && settings.aovMask) {
    std::cerr << "illum: error: AOVs need an EXR output (-o out.exr)\n";
    return kExitUsage;
  }
  scene.keepObjectIds = settings.aovMask & aovBit(Aov::ObjectId);
  Diagnostics diagnostics;
  if (int rc = loadSceneForRender(opt, outputs, true, "illum", scene, diagnostics)) return rc;
  const size_t loadWarnings = diagnostics.warningCount();
  const size_t loadDiagnostics = diagnostics.all().size();

  const RenderDesc& r = d.render;
  const PixelRegion region = settings.fullRegion();
  const bool part = !settings.region.empty() || !opt.samples.empty();
  const int total = settings.spp - int(settings.sampleBegin);  // samples per pixel to take
  const std::string lightsText = scene.lookdev
                                     ? fmt::format("{} lights", scene.render().lights.size())
                                     : scene.plan.census.text();
  const TextureList* textureList = scene.textures ? &scene.textures->textures() : nullptr;
  const std::string texturesText =
      textureList && textureList->size()
          ? fmt::format(", textures {:.2f} s ({} maps: {} converted, {} from the cache)",
                        scene.textureSeconds, textureList->size(), textureList->cacheConversions(),
                        textureList->cacheReuses())
          : std::string();
  // The model's own triangles and materials, as illum info counts them: the default studio's
  // ground (two triangles, one material) is said apart.
  const uint64_t modelTriangles = scene.model.mesh.triangleCount() - (scene.studio ? 2 : 0);
  const uint64_t modelMaterials = listedMaterialCount(scene.model) - (scene.studio ? 1 : 0);
  if (!opt.quiet && jsonStderr()) {
    Json e = Json::object();
    e["event"] = "start";
    e["version"] = ILLUM_VERSION;
    e["triangles"] = modelTriangles;
    e["materials"] = modelMaterials;
    e["studio_ground"] = scene.studio;
    e["lights"] =
        uint64_t(scene.lookdev ? scene.render().lights.size() : scene.plan.census.count());
    e["lights_text"] = lightsText;
    e["width"] = r.width;
    e["height"] = r.height;
    if (!settings.region.empty()) {
      Json reg = Json::array();
      for (int v : {region.x0, region.y0, region.x1, region.y1}) reg.push(v);
      e["region"] = reg;
    }
    e["sample_begin"] = uint64_t(settings.sampleBegin);
    e["spp"] = total;
    e["max_depth"] = r.maxDepth;
    e["seed"] = uint64_t(r.seed);
    e["load_seconds"] = scene.loadSeconds;
    e["texture_seconds"] = scene.textureSeconds;
    if (textureList) {
      e["texture_maps"] = uint64_t(textureList->size());
      e["textures_converted"] = uint64_t(textureList->cacheConversions());
      e["textures_cached"] = uint64_t(textureList->cacheReuses());
    }
    e["build_seconds"] = scene.buildSeconds;
    if (!d.camera.from) e["camera"] = scene.plan.cameraWhy;
    emitEvent(e);
  } else if (!opt.quiet) {
    std::string parts;
    if (!settings.region.empty())
      parts +=
          fmt::format(", region [{}, {}) x [{}, {})", region.x0, region.x1, region.y0, region.y1);
    if (!opt.samples.empty())
      parts += fmt::format(", samples [{}, {})", settings.sampleBegin, settings.spp);
    std::cerr << fmt::format(
        "illum {}: {} triangles, {} materials{}, {}; {}x{}{}, {} spp, max depth {}, seed {}; "
        "load {:.2f} s{}, build {:.2f} s\n",
        ILLUM_VERSION, modelTriangles, modelMaterials,
        scene.studio ? " (and the studio's ground)" : "", lightsText, r.width, r.height, parts,
        total, r.maxDepth, r.seed, scene.loadSeconds, texturesText, scene.buildSeconds);
    if (!d.camera.from && !scene.lookdev)
      std::cerr << scene.plan.cameraWhy << " (--up, --view or [camera] change it)\n";
  }

  Renderer renderer(scene.render(), settings);
  Film film = renderer.makeFilm();
  const CheckpointFields identity = renderIdentity(scene, settings);
  const std::filesystem::path checkpoint = checkpointPath(output);
  std::error_code ec;
  if (opt.resume) {
    if (std::filesystem::exists(checkpoint, ec)) {
      Film stored;
      CheckpointFields fields;
      std::string problem = readCheckpoint(checkpoint, stored, fields);
      if (problem.empty()) problem = identityMismatch(fields, identity, true);
      if (problem.empty() && !(stored.channels() == film.channels()))
        problem = "its channels differ from this render's";
      if (problem.empty() && stored.maxCount() > uint32_t(total))
        problem = fmt::format("its pixels hold up to {} spp, more than the {} asked for",
                              stored.maxCount(), total);
      if (!problem.empty()) {
        std::cerr << fmt::format("illum: error: cannot resume from {}: {}\n", checkpoint.string(),
                                 problem);
        return kExitLoad;
      }
      film = std::move(stored);
      if (!opt.quiet)
        std::cerr << fmt::format("resuming from {}: {} of {} spp done\n", checkpoint.string(),
                                 film.minCount(), total);
    } else if (!opt.quiet) {
      std::cerr << fmt::format("no checkpoint {}: rendering from the first sample\n",
                               checkpoint.string());
    }
  }

  // What is written: the EXR (and preview) with the film as it is, and, when asked, its
  // checkpoint. `complete`: every pixel has its samples (or a limit stopped the render).
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  uint64_t invalid = 0, samplesThisRun = 0;
  uint32_t reached = 0;  // the last pass end every pixel got to (from sampleBegin)
  std::string stoppedBy;
  auto writeOutputs = [&](bool complete, bool withCheckpoint) -> int {
    const uint32_t done = film.minCount();
    ExrMetadata meta;
    meta.renderTimeSeconds = float(elapsed());
    meta.samplesPerPixel = int(complete ? film.maxCount() : done);
    meta.strings["software"] = std::string("illum ") + ILLUM_VERSION;
    meta.strings["capDate"] = capDateNow();
    meta.strings["illum/version"] = ILLUM_VERSION;
    meta.strings["illum/commandLine"] = opt.commandLine;
    meta.strings["illum/host"] = hostName();
    if (!opt.jobId.empty()) meta.strings["illum/jobId"] = opt.jobId;
    meta.strings["illum/scene"] = d.sceneFile.empty() ? d.objPath.string() : d.sceneFile.string();
    meta.strings["illum/obj"] = d.objPath.string();
    meta.strings["illum/seed"] = std::to_string(r.seed);
    meta.strings["illum/spp"] = std::to_string(complete ? film.maxCount() : done);
    meta.strings["illum/sppRequested"] = std::to_string(total);
    meta.strings["illum/samplesDone"] = std::to_string(done);
    meta.strings["illum/samplesTotal"] = std::to_string(film.totalSamples());
    meta.strings["illum/maxDepth"] = std::to_string(r.maxDepth);
    meta.strings["illum/threads"] = std::to_string(renderer.threads());
    meta.strings["illum/policy"] = policyName(scene.policy);
    meta.strings["illum/sceneHash"] = identity.at("sceneHash");
    meta.strings["illum/region"] = identity.at("region");
    meta.strings["illum/samples"] = identity.at("samples");
    meta.strings["illum/sampler"] = identity.at("sampler");
    meta.strings["illum/clampIndirect"] = identity.at("clampIndirect");
    meta.strings["illum/noiseThreshold"] = identity.at("noiseThreshold");
    if (settings.adaptive()) meta.strings["illum/adaptiveMinSpp"] = identity.at("adaptiveMinSpp");
    meta.strings["illum/aovs"] = identity.at("aovs");
    if (settings.aovMask & aovBit(Aov::ObjectId))
      meta.strings["illum/objectIds"] = idTable(scene.renderMesh().objectNames, 1);
    if (settings.aovMask & aovBit(Aov::MaterialId)) {
      std::vector<std::string> names;
      for (const auto& m : scene.model.materials) names.push_back(m.name);
      meta.strings["illum/materialIds"] = idTable(names, 0);
    }
    if (!stoppedBy.empty()) meta.strings["illum/stoppedBy"] = stoppedBy;
    try {
      // Named without loading OpenColorIO when the config states it plainly (imaging/imaging.h).
      const ColorConfigIdentity& cc = colorConfigIdentity();
      meta.strings["illum/workingColorSpace"] = cc.workingSpace;
      meta.strings["illum/ocioConfig"] = cc.source;
    } catch (const std::exception& e) {
      std::cerr << "illum: error: " << printable(e.what()) << '\n';
      return kExitWrite;
    }
    meta.strings["illum/environment"] = scene.environmentSummary;
    meta.strings["illum/complete"] = complete ? "true" : "false";
    meta.strings["illum/renderSeconds"] = fmt::format("{:.3f}", elapsed());
    ExrWriteOptions wopt;
    wopt.half = opt.half;
    const FilmImage image = film.resolve(settings.aovMask);
    const OutputLock lock(output);  // the EXR, its preview and checkpoint are written together
    if (withCheckpoint) {
      CheckpointFields fields = identity;
      fields["complete"] = complete ? "true" : "false";
      fields["sppRequested"] = std::to_string(total);
      // The sample index every pixel has reached (adaptive pixels that stopped count as there).
      fields["reached"] = std::to_string(settings.sampleBegin + reached);
      // The render's metadata, for a merge of checkpoints without their EXRs (a value with a
      // newline, which the header cannot hold, is left out).
      for (const auto& [k, v] : meta.strings)
        if (isRenderMetadata(k) && v.find('\n') == std::string::npos) fields[kMetaPrefix + k] = v;
      if (std::string err = writeCheckpoint(checkpoint, film, fields); !err.empty()) {
        std::cerr << "illum: error: " << err << '\n';
        return kExitWrite;
      }
    }
    if (displayOutput) {
      PreviewRequest request;
      request.alpha = false;  // as the preview below
      if (std::string err = writePreviewImage(output, image.rgba, request); !err.empty()) {
        std::cerr << "illum: error: " << err << '\n';
        return kExitWrite;
      }
    } else if (std::string err = writeExr(output, image, r.width, r.height, meta, wopt);
               !err.empty()) {
      std::cerr << "illum: error: " << err << '\n';
      return kExitWrite;
    }
    if (!preview.empty()) {
      // The preview shows the render as it is, environment included: its RGB is not
      // premultiplied over black (dissolve lets the environment through; the matte's alpha is a
      // shadow), so writing alpha would make viewers cut or un-premultiply it.
      PreviewRequest previewRequest;
      previewRequest.alpha = false;
      if (std::string err = writePreviewImage(preview, image.rgba, previewRequest); !err.empty()) {
        std::cerr << "illum: error: " << err << '\n';
        return kExitWrite;
      }
    }
    if (complete && !withCheckpoint && std::filesystem::exists(checkpoint, ec))
      std::filesystem::remove(checkpoint, ec);  // the finished image supersedes it
    return kExitOk;
  };

  // The samples a pass to count `end` would add.
  auto passSamples = [&](int end) {
    uint64_t n = 0;
    for (size_t p = 0; p < film.pixels(); ++p)
      if (film.count(p) < uint32_t(end) && !renderer.converged(film, p))
        n += uint64_t(end) - film.count(p);
    return n;
  };

  RenderProgress progress;
  progress.samplesTotal = passSamples(total);
  // Signals during the passes stop them gracefully; once they end (and while the outputs are
  // written) a signal kills at once, as before, leaving the previous outputs untouched.
  std::optional<GracefulInterrupt> interrupt(std::in_place);
  int interruptSignal = 0;
  // The renderer stops at `pause`: a signal, or the next --write-every deadline.
  std::atomic<bool> pause{false}, watching{true};
  std::atomic<double> nextWrite{opt.writeEvery > 0 ? opt.writeEvery : INFINITY};
  std::thread watcher([&] {
    while (watching.load()) {
      if (interrupt->requested().load() || elapsed() >= nextWrite.load()) pause.store(true);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  bool interrupted = false;
  int rc = kExitOk;
  try {
    ProgressReporter reporter(opt.quiet ? ProgressMode::None : opt.progress, &progress.samplesDone,
                              progress.samplesTotal);
    bool first = true;
    for (int end : passEnds(settings)) {
      if (passSamples(end) == 0) {
        reached = uint32_t(end);
        continue;
      }
      // --time-limit: a pass starts only if, at this run's rate so far, it ends in time.
      if (opt.timeLimit > 0 && !first && samplesThisRun > 0) {
        const double perSample = elapsed() / double(samplesThisRun);
        if (elapsed() + perSample * double(passSamples(end)) > opt.timeLimit) {
          stoppedBy = "time-limit";
          break;
        }
      }
      first = false;
      while (passSamples(end) > 0) {
        const PassResult pr = renderer.renderPass(film, end, &progress, &pause);
        invalid += pr.invalidSamples;
        samplesThisRun += pr.samples;
        if (!pr.interrupted) break;
        if (interrupt->requested().load()) {
          interrupted = true;
          break;
        }
        // A --write-every deadline: the image so far, then on with the same pass. The next
        // deadline counts from the end of the write: set before it, a write slower than the
        // interval paused the next pass at once, and the render never went on.
        const double due = nextWrite.exchange(INFINITY);
        pause.store(false);
        if (elapsed() < due) {  // (the watcher paused on a deadline read before the last write)
          nextWrite.store(due);
          continue;
        }
        if ((rc = writeOutputs(false, true)) != kExitOk) break;
        nextWrite.store(elapsed() + opt.writeEvery);
      }
      if (interrupted || rc != kExitOk) break;
      reached = uint32_t(end);
    }
    // Adaptive pixels that stopped early leave the count below its upper bound: a finished
    // render shows 100%.
    if (!interrupted && stoppedBy.empty()) progress.samplesDone.store(progress.samplesTotal);
    reporter.finish();
  } catch (const std::exception& e) {
    watching.store(false);
    watcher.join();
    std::cerr << "illum: error: render failed: " << e.what() << '\n';
    return kExitRender;
  }
  watching.store(false);
  watcher.join();
  interruptSignal = interrupt->signal();
  interrupt.reset();
  if (rc != kExitOk) return rc;
  if (invalid)
    diagnostics.warn(
        fmt::format("{} samples had NaN/Inf (or above 1e12) radiance and were dropped", invalid),
        "invalid-samples");

  // The summary event of --progress json: the files written, the samples and their rate, the
  // pixels' spp range, the warnings.
  auto summaryEvent = [&](bool wroteCheckpoint) {
    const double seconds = elapsed();
    Json e = Json::object();
    e["event"] = "summary";
    Json files = Json::array();
    files.push(output.string());
    if (!preview.empty()) files.push(preview.string());
    if (wroteCheckpoint) files.push(checkpoint.string());
    e["wrote"] = files;
    e["render_seconds"] = seconds;
    e["samples"] = samplesThisRun;
    e["samples_per_second"] = seconds > 0 ? double(samplesThisRun) / seconds : 0.0;
    e["threads"] = renderer.threads();
    e["spp_min"] = uint64_t(film.minCount());
    e["spp_max"] = uint64_t(film.maxCount());
    e["spp_mean"] = double(film.totalSamples()) / double(film.pixels());
    if (!stoppedBy.empty()) e["stopped_by"] = stoppedBy;
    e["warnings"] = uint64_t(diagnostics.warningCount());
    return e;
  };
  if (interrupted) {
    const int sig = interruptSignal;
    if ((rc = writeOutputs(false, true)) != kExitOk) return rc;
    const double share = double(film.totalSamples()) / double(film.pixels() * uint64_t(total));
    std::string again = opt.commandLine;
    if (!opt.resume) again += " --resume";
    // (Stopped mid-pass, pixels hold different counts: the range, as a resume will see it.)
    const uint32_t low = film.minCount(), high = film.maxCount();
    if (jsonStderr()) {
      // (Even under --quiet: the command to continue with is what the caller needs.)
      Json e = summaryEvent(true);
      e["interrupted_by"] = signalName(sig);
      e["samples_share"] = share;
      e["continue_with"] = again;
      emitEvent(e);
      return 128 + sig;
    }
    std::cerr << fmt::format(
        "illum: interrupted by {}: kept {} spp ({:.0f}% of the samples) in {} and its checkpoint "
        "{}\n  continue with: {}\n",
        signalName(sig), low == high ? fmt::format("{}", low) : fmt::format("{} to {}", low, high),
        100 * share, output.string(), checkpoint.string(), again);
    return 128 + sig;
  }

  const bool keep = part || opt.keepCheckpoint || !stoppedBy.empty();
  if ((rc = writeOutputs(true, keep)) != kExitOk) return rc;
  const double seconds = elapsed();
  if (!opt.quiet && jsonStderr()) {
    emitEvent(summaryEvent(keep));
  } else if (!opt.quiet) {
    std::string limits;
    if (stoppedBy == "time-limit")
      limits = fmt::format("; time limit: stopped at {} of {} spp (resume with --resume)",
                           film.maxCount(), total);
    if (settings.adaptive())
      limits += fmt::format("; noise threshold: {:.1f} spp per pixel on average",
                            double(film.totalSamples()) / double(film.pixels()));
    std::cerr << fmt::format("wrote {}{}{}; render {:.2f} s, {:.2f} Msamples/s on {} thread{}{}\n",
                             output.string(), preview.empty() ? "" : " and " + preview.string(),
                             keep ? " and " + checkpoint.string() : "", seconds,
                             seconds > 0 ? double(samplesThisRun) / seconds * 1e-6 : 0,
                             renderer.threads(), renderer.threads() == 1 ? "" : "s", limits);
  }
  if (diagnostics.warningCount() > loadWarnings) {
    printDiagnostics(diagnostics, loadDiagnostics, size_t(-1));
    if (opt.strict) return kExitLoad;
  }
  return kExitOk;
}

}  // namespace illum
