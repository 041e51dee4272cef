#include "app/cli.h"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <iostream>
#include <optional>
#include <string_view>
#include <vector>

#include "app/commands.h"
#include "app/farm_cli.h"
#include "app/json_stderr.h"
#include "app/number_checks.h"
#include "app/shell_quote.h"
#include "app/shorthands.h"
#include "core/version.h"

namespace illum {

namespace {

// Levenshtein distance, for "did you mean".
size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// The first word must name a command: CLI11 said only "A subcommand is required" for
// `illum rendr x.obj` or `illum -v`. Empty when it is one (or asks for help or the version).
std::string unknownCommand(CLI::App& app, int argc, char** argv) {
  if (argc < 2) return {};
  const std::string_view word = argv[1];
  if (word == "-h" || word == "--help" || word == "--version") return {};
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    if (sub->check_name(std::string(word))) return {};
    names.push_back(sub->get_name());
  }
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  if (word.starts_with("-"))
    return fmt::format("unknown option '{}' before the command (one of {})", word, list);
  std::string best;
  size_t bestDistance = 3;  // at most two edits away
  for (const std::string& n : names)
    if (const size_t d = editDistance(word, n); d < bestDistance) best = n, bestDistance = d;
  return fmt::format("unknown command '{}'{}; the commands are {}", word,
                     best.empty() ? "" : fmt::format(" (did you mean '{}'?)", best), list);
}

// "--name=" with nothing after it: CLI11 would take the next word as the value (so
// `--job-name= --dry-run` named the job "--dry-run" and submitted it). Returns the first such
// word before a "--".
const char* emptyEqualsValue(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--") break;
    if (a.size() > 3 && a.starts_with("--") && a.find('=') == a.size() - 1) return argv[i];
  }
  return nullptr;
}

// A file name option given as "" would otherwise mean "not given" and fall back to a default.
const CLI::Validator kFileName(
    [](std::string& value) {
      return value.empty() ? std::string("an empty file name") : std::string();
    },
    "FILE");

const char* kExitCodeHelp =
    "Exit codes: 0 success, 1 usage error, 2 scene/asset load error (unreadable main input;\n"
    "with --strict also any warning), 3 render failure, 4 output write error.";
// (lookdev has no --strict.)
const char* kLookdevExitCodeHelp =
    "Exit codes: 0 success, 1 usage error, 2 load error (an unreadable library or environment\n"
    "map, a material it lacks), 3 render failure, 4 output write error.";

}  // namespace

int runCli(int argc, char** argv) {
  // --progress json: every line on stderr is JSON from the first one, usage errors included.
  std::optional<JsonStderr> jsonStderr;
  if (argumentsAskForJson(argc, argv)) jsonStderr.emplace();
  CLI::App app{
      fmt::format("illum {} - a physically based path tracer for Wavefront OBJ/MTL", ILLUM_VERSION),
      "illum"};
  app.require_subcommand(1);
  app.footer(kExitCodeHelp);
  app.set_version_flag("--version", std::string("illum ") + ILLUM_VERSION);

  // render
  RenderOptions render;
  Shorthands shorthand;
  int& spp = shorthand.spp;
  int& threads = shorthand.threads;
  int& maxDepth = shorthand.maxDepth;
  int64_t& seed = shorthand.seed;
  std::string& res = shorthand.res;
  std::string& sampler = shorthand.sampler;
  std::string progress = "auto";
  std::string& up = shorthand.up;
  std::string& view = shorthand.view;
  auto* r = app.add_subcommand("render", "Render an OBJ or a scene file (.toml) to EXR");
  r->add_option("scene", render.scene, "Scene file (.toml) or bare .obj")->required();
  r->add_option("-o,--output", render.output,
                "Output image: .exr (scene-linear), or .png, .jpg, .tif through the OCIO view "
                "(default: the scene's output.file, else <obj name>.exr)")
      ->check(kFileName);
  r->add_option("--preview", render.preview, "Also write a PNG/JPEG through the OCIO view")
      ->check(kFileName);
  r->add_flag("--no-preview", render.noPreview,
              "Write no preview, not even the scene's output.preview (farm parts use it)");
  r->add_option("--spp", spp, "Samples per pixel (render.spp)")->check(CLI::Range(1, 1 << 24));
  r->add_option("--res", res, "Resolution WxH (render.width, render.height)");
  r->add_option("--seed", seed, "Sampler seed (render.seed)")->check(CLI::Range(0LL, 0xffffffffLL));
  r->add_option("--threads", threads, "Worker threads, 0 = all cores (never changes the image)")
      ->check(CLI::Range(0, 4096));
  r->add_option("--max-depth", maxDepth,
                "Maximum path segments, camera ray included (render.max_depth)")
      ->check(CLI::Range(1, 1024));
  // Repeatable options take one value per use, so that they may come before the scene (each
  // took every word after it: `--set render.spp=1 scene.toml` said "scene is required").
  r->add_option("--set", render.sets, "Override a scene-file key: section.key=value (TOML value)")
      ->take_all()
      ->allow_extra_args(false);
  r->add_option("--search-path", render.searchPaths, "Extra directory to search for MTL/textures")
      ->allow_extra_args(false);
  r->add_flag("--strict", render.strict, "Any warning makes the exit code 2");
  std::string& policy = shorthand.policy;
  r->add_option("--policy", policy,
                "Material interpretation: physical (default), classic (the 1995 equations) or "
                "blender (Blender 3.4's importer) (render.policy)")
      ->check(CLI::IsMember({"physical", "classic", "blender"}));
  r->add_flag("-q,--quiet", render.quiet, "No progress or summary on stderr");
  r->add_flag("--half", render.half, "Write 16-bit half float channels instead of 32-bit float");
  r->add_flag("--allow-outside", render.allowOutside,
              "Let the scene read files outside its folders, and a scene file's [output] write "
              "outside its folder and the current directory (see Security in README)");
  r->add_option("--progress", progress, "Progress display: auto, bar, lines, json, none")
      ->check(CLI::IsMember({"auto", "bar", "lines", "json", "none"}));
  // Long renders (README): parts, checkpoints, limits, AOVs.
  r->add_option("--crop", render.crop,
                "Render pixels X0 <= x < X1, Y0 <= y < Y1 (y from the top) of the image; the EXR "
                "keeps the full display window")
      ->expected(4)
      ->type_name("X0 Y0 X1 Y1");
  r->add_option("--tile", render.tile,
                "Render tile K of N (K from 0, row by row from the top left; see README)")
      ->type_name("K/N");
  r->add_option("--samples", render.samples,
                "Render sample indices A <= s < B only (a part for illum merge)")
      ->type_name("A:B");
  r->add_option("--aov", render.aovs,
                "Extra EXR channels: albedo,normal,depth,position,variance,spp,objectid,"
                "materialid (output.aovs)");
  r->add_option("--write-every", render.writeEvery,
                "Rewrite the EXR (marked incomplete) and its checkpoint every SECONDS (0: only at "
                "the end)")
      ->type_name("SECONDS")
      ->check(finiteAtLeast(0));
  r->add_option("--time-limit", render.timeLimit,
                "Stop after the last pass that fits in SECONDS of rendering (the image is "
                "complete at the spp reached; 0: no limit)")
      ->type_name("SECONDS")
      ->check(finiteAtLeast(0));
  r->add_option("--noise-threshold", render.noiseThreshold,
                "Adaptive sampling: a pixel stops once the relative standard error of its mean "
                "is below T (e.g. 0.01)")
      ->type_name("T")
      ->check(finiteAtLeast(0));
  r->add_option("--adaptive-min-spp", render.adaptiveMinSpp,
                "With --noise-threshold: samples before a pixel may stop, and the interval of the "
                "checks (default 16)")
      ->check(CLI::Range(1, 1 << 24));
  r->add_option("--clamp-indirect", render.clampIndirect,
                "Clamp each contribution of light that bounced twice or more to at most L "
                "(firefly clamp; off by default)")
      ->type_name("L")
      ->check(finiteAtLeast(0));
  r->add_option("--up", up,
                "The model's up axis for the auto camera: x, y, z, -x, -y, -z (camera.up; default: "
                "detected)")
      ->check(CLI::IsMember({"x", "y", "z", "-x", "-y", "-z"}));
  r->add_option("--view", view,
                "Auto camera view: three-quarter (default), front, back, left, right, top, bottom "
                "(camera.view)")
      ->check(CLI::IsMember({"three-quarter", "front", "back", "left", "right", "top", "bottom"}));
  r->add_option("--sampler", sampler,
                "sobol (stratified, default) or independent (render.sampler; see README, Long "
                "renders)")
      ->check(CLI::IsMember({"sobol", "independent"}));
  r->add_option(
       "--pass-spp", render.passSpp,
       "Samples per pixel of each pass (default: 1, 2, 4, ... 32); never changes the image")
      ->check(CLI::Range(1, 1 << 24));
  r->add_flag("--resume", render.resume,
              "Continue from OUTPUT.checkpoint (left by an interrupted, time-limited or partial "
              "render) to the requested spp");
  r->add_flag("--keep-checkpoint", render.keepCheckpoint,
              "Keep OUTPUT.checkpoint after a complete render (to continue it to more spp later)");
  r->add_option("--job-id", render.jobId,
                "Record a scheduler's job id as illum/jobId (illum merge lists each part's)");
  r->footer(kExitCodeHelp);

  // merge
  MergeOptions merge;
  auto* m = app.add_subcommand(
      "merge", "Merge parts (--tile/--crop regions, --samples ranges) into the full image");
  m->add_option("parts", merge.parts, "Part EXRs (each with its .checkpoint beside it)")
      ->required();
  m->add_option("-o,--output", merge.output, "Merged EXR")->required()->check(kFileName);
  m->add_flag("--half", merge.half, "Write 16-bit half float RGBA");
  m->add_flag("-q,--quiet", merge.quiet, "No summary on stderr");
  m->add_option("--job-id", merge.jobId, "Record a scheduler's job id as illum/jobId");
  m->footer(
      "Exit codes: 0 success, 1 usage error, 2 parts missing, unreadable or not from one "
      "render, 4 output write error.");

  // farm slurm, farm status
  std::shared_ptr<FarmCli> farm = addFarmCommands(app);

  // info
  InfoOptions info;
  auto* i = app.add_subcommand("info", "Report what was read and what each material became");
  i->add_option("scene", info.scene, "Scene file (.toml) or bare .obj")->required();
  i->add_option("--set", info.sets, "Override a scene-file key: section.key=value")
      ->take_all()
      ->allow_extra_args(false);
  i->add_option("--search-path", info.searchPaths, "Extra directory to search for MTL/textures")
      ->allow_extra_args(false);
  i->add_flag("--strict", info.strict, "Any warning makes the exit code 2");
  i->add_flag("--json", info.json,
              "Print the report as one JSON document (its schema: docs/info-schema.json)");
  // The render's own shorthands, so that info reports the camera and settings that the same
  // `illum render` command line would use.
  Shorthands infoShort;
  i->add_option("-o,--output", info.output, "The output `illum render -o` would be given")
      ->check(kFileName);
  i->add_option("--preview", info.preview, "The preview `illum render --preview` would be given")
      ->check(kFileName);
  i->add_flag("--no-preview", info.noPreview, "As `illum render --no-preview`");
  i->add_option("--spp", infoShort.spp, "Samples per pixel (render.spp)")
      ->check(CLI::Range(1, 1 << 24));
  i->add_option("--res", infoShort.res, "Resolution WxH (render.width, render.height)");
  i->add_option("--seed", infoShort.seed, "Sampler seed (render.seed)")
      ->check(CLI::Range(0LL, 0xffffffffLL));
  i->add_option("--threads", infoShort.threads, "Worker threads, 0 = all cores")
      ->check(CLI::Range(0, 4096));
  i->add_option("--max-depth", infoShort.maxDepth, "Maximum path segments (render.max_depth)")
      ->check(CLI::Range(1, 1024));
  i->add_option("--up", infoShort.up, "The model's up axis for the auto camera (camera.up)")
      ->check(CLI::IsMember({"x", "y", "z", "-x", "-y", "-z"}));
  i->add_option("--view", infoShort.view, "Auto camera view (camera.view)")
      ->check(CLI::IsMember({"three-quarter", "front", "back", "left", "right", "top", "bottom"}));
  i->add_option("--sampler", infoShort.sampler, "sobol or independent (render.sampler)")
      ->check(CLI::IsMember({"sobol", "independent"}));
  i->add_option("--policy", infoShort.policy,
                "Material interpretation: physical, classic or blender (render.policy)")
      ->check(CLI::IsMember({"physical", "classic", "blender"}));
  i->add_flag("--allow-outside", info.allowOutside,
              "Let the scene read files outside its folders (see Security in README)");
  i->footer(kExitCodeHelp);

  // lookdev
  LookdevOptions lookdev;
  std::string lookdevRes, lookdevProgress = "auto";
  auto* l = app.add_subcommand(
      "lookdev",
      "Render materials of an MTL library on a shader ball: contact sheets, sweeps, "
      "turntables, --watch and a live page");
  l->add_option("library", lookdev.library, "MTL library")->required();
  l->add_option("--material", lookdev.materials,
                "Material to show (repeatable; default: every material of the library)")
      ->allow_extra_args(false);
  l->add_option("-o,--output", lookdev.output,
                "Sheet EXR, one part per cell (default: <library>-lookdev.exr)")
      ->check(kFileName);
  l->add_option("--preview", lookdev.preview, "Sheet PNG (default: the EXR's name, .png)")
      ->check(kFileName);
  l->add_option("--sweep", lookdev.sweeps,
                "One cell per value: KEY=V1,V2 (Ns=10,50,200, Kd=0.8,0.2,0.2;0.2,0.8,0.2, "
                "illum=2,3,5, map_Kd.-s=1,2,4); two sweeps give a grid")
      ->allow_extra_args(false);
  l->add_option("--turntable", lookdev.turntable,
                "Render N frames with the environment turning once: OUT.0001.exr/.png ...")
      ->check(CLI::Range(1, 10000));
  l->add_option("--res", lookdevRes, "Resolution of each cell WxH (default 512x512)");
  l->add_option("--spp", lookdev.spp, "Samples per pixel (default 64)")
      ->check(CLI::Range(1, 1 << 24));
  l->add_option("--seed", lookdev.seed, "Sampler seed")->check(CLI::Range(0LL, 0xffffffffLL));
  l->add_option("--threads", lookdev.threads, "Worker threads, 0 = all cores")
      ->check(CLI::Range(0, 4096));
  l->add_option("--max-depth", lookdev.maxDepth, "Maximum path segments (default 16)")
      ->check(CLI::Range(1, 1024));
  l->add_option("--columns", lookdev.columns, "Cells per row of the sheet (default: automatic)")
      ->check(CLI::Range(1, 1000));
  l->add_option("--ball", lookdev.ball, "shaderball (default), sphere, cube or plane")
      ->check(CLI::IsMember({"shaderball", "sphere", "cube", "plane"}));
  l->add_flag("--closeup", lookdev.closeup, "Frame the top of the ball");
  l->add_flag("--check", lookdev.check,
              "Add a grey card (18 % grey ball) and a chrome ball for matching the environment");
  l->add_flag("--no-ground", lookdev.noGround,
              "No ground plane (default: an illum 10 shadow matte)");
  l->add_flag("--no-labels", lookdev.noLabels, "No label bands under the cells");
  l->add_option("--env", lookdev.env,
                "Lat-long environment map (.exr, .hdr, ...; default: the generated studio)");
  l->add_option("--env-rotation", lookdev.envRotation, "Environment rotation about +Y, degrees")
      ->check(finiteNumber());
  l->add_option("--env-intensity", lookdev.envIntensity, "Environment multiplier (default 1)")
      ->check(finiteAtLeast(0));
  l->add_option("--policy", lookdev.policy, "Material interpretation: physical, classic, blender")
      ->check(CLI::IsMember({"physical", "classic", "blender"}));
  l->add_flag("--watch", lookdev.watch,
              "Keep rendering one material progressively, rewrite the images after every pass, "
              "restart when the MTL, its textures or the environment change");
  CLI::Option* serve =
      l->add_option("--serve", lookdev.serve,
                    "Like --watch, and serve a live page on PORT (0: any free port)")
          ->check(CLI::Range(0, 65535));
  l->add_option("--bind", lookdev.bind,
                "Address --serve listens on (default 127.0.0.1, loopback only)")
      ->needs(serve)
      ->check(CLI::Validator(
          [](std::string& v) {
            return v.empty() ? std::string("an empty address") : std::string();
          },
          "ADDRESS"));
  l->add_option("--max-updates", lookdev.maxUpdates,
                "--watch/--serve: stop after N complete renders (default: until interrupted)")
      ->check(CLI::Range(1, 1 << 30));
  l->add_option("--search-path", lookdev.searchPaths, "Extra directory to search for textures")
      ->allow_extra_args(false);
  l->add_flag("--allow-outside", lookdev.allowOutside,
              "Let the library read files outside its folder and the current directory");
  l->add_flag("-q,--quiet", lookdev.quiet, "No progress or summary on stderr");
  l->add_option("--progress", lookdevProgress, "Progress display: auto, bar, lines, json, none")
      ->check(CLI::IsMember({"auto", "bar", "lines", "json", "none"}));
  l->footer(kLookdevExitCodeHelp);

  // compare (flags in app/compare_command.cpp)
  CompareOptions compare;
  CompareCliState compareCli;
  auto* c = addCompareCommand(app, compare, compareCli);

  // test (flags in app/test_command.cpp)
  TestOptions test;
  auto* t = addTestCommand(app, test);

  try {
    if (std::string error = unknownCommand(app, argc, argv); !error.empty())
      throw CLI::ExtrasError(error, CLI::ExitCodes::ExtrasError);
    if (const char* word = emptyEqualsValue(argc, argv))
      throw CLI::ArgumentMismatch(std::string(word) + " needs a value after '='");
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    setJsonMessageLevel("error");  // the message and its "Run with --help" line
    app.exit(e);
    return kExitUsage;
  }

  try {
    if (r->parsed()) {
      render.commandLine = shellCommandLine(argc, argv);
      parseProgressMode(progress, &render.progress);
      if (std::string error; !appendShorthands(shorthand, render.sets, error)) {
        std::cerr << "illum render: error: " << error << '\n';
        return kExitUsage;
      }
      return runRender(render);
    }
    if (l->parsed()) {
      lookdev.commandLine = shellCommandLine(argc, argv);
      parseProgressMode(lookdevProgress, &lookdev.progress);
      if (!lookdevRes.empty() && !parseResolution(lookdevRes, lookdev.width, lookdev.height)) {
        std::cerr << "illum lookdev: error: --res expects WxH with W and H in 1-32768, e.g. "
                     "256x256, not '"
                  << lookdevRes << "'\n";
        return kExitUsage;
      }
      return runLookdev(lookdev);
    }
    if (i->parsed()) {
      if (std::string error; !appendShorthands(infoShort, info.sets, error)) {
        std::cerr << "illum info: error: " << error << '\n';
        return kExitUsage;
      }
      return runInfo(info);
    }
    if (m->parsed()) {
      merge.commandLine = shellCommandLine(argc, argv);
      return runMerge(merge);
    }
    if (c->parsed()) {
      if (std::string err = finishCompareOptions(compare, compareCli); !err.empty()) {
        std::cerr << "illum compare: error: " << err << '\n';
        return kExitUsage;
      }
      return runCompare(compare);
    }
    if (t->parsed()) return runTest(test);
    if (int rc = runFarmCommand(*farm); rc >= 0) return rc;
  } catch (const std::exception& e) {
    std::cerr << "illum: error: " << e.what() << '\n';
    return kExitRender;
  }
  return kExitUsage;
}

}  // namespace illum
