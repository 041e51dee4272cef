// The subcommands. Each returns an ExitCode (app/cli.h).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "app/compare_files.h"
#include "app/farm_plan.h"
#include "app/progress.h"

namespace CLI {
class App;
}

namespace illum {

struct RenderOptions {
  std::string scene;
  std::string output;             // -o
  std::string preview;            // --preview
  bool noPreview = false;         // --no-preview: not even the scene's output.preview
  std::vector<std::string> sets;  // --set, then the shorthands appended in order
  std::vector<std::string> searchPaths;
  bool strict = false;
  bool quiet = false;
  bool half = false;
  bool allowOutside = false;  // --allow-outside: reads and scene-file outputs may leave the
                              // scene's folders
  ProgressMode progress = ProgressMode::Auto;
  std::string commandLine;
  // Long renders (README): parts, limits, AOVs, checkpoints.
  std::vector<int> crop;      // --crop X0 Y0 X1 Y1
  std::string tile;           // --tile K/N
  std::string samples;        // --samples A:B
  std::string aovs;           // --aov a,b,c (empty: the scene file's output.aovs)
  double writeEvery = 0;      // --write-every SECONDS
  double timeLimit = 0;       // --time-limit SECONDS
  double noiseThreshold = 0;  // --noise-threshold T
  int adaptiveMinSpp = 0;     // --adaptive-min-spp N (0: 16, at most spp)
  float clampIndirect = 0;    // --clamp-indirect L
  int passSpp = 0;            // --pass-spp N (0: progressive 1, 2, 4, ... 32)
  bool resume = false;
  bool keepCheckpoint = false;
  std::string jobId;  // --job-id: a scheduler's id for this run, recorded as illum/jobId
};

struct MergeOptions {
  std::vector<std::string> parts;
  std::string output;
  bool half = false;
  bool quiet = false;
  std::string jobId;  // --job-id, as for render
  std::string commandLine;
};

// `illum farm slurm` (README, Rendering on a cluster).
struct FarmSlurmOptions {
  std::string scene, output, workDir, illum, textureCache;
  int tiles = 1, chunks = 1;
  SbatchSettings sbatch;
  bool dryRun = false, wait = false, resume = false;
  double writeEvery = 30;
  std::vector<std::string> sets;        // the render options as --set values, for the split
  std::vector<std::string> renderArgs;  // the render options as given, for every part
  std::vector<std::string> mergeArgs;   // --half
  bool adaptive = false;                // --noise-threshold was given
  RenderOptions render;                 // the render options, checked as render checks them
};

struct FarmStatusOptions {
  std::string workDir;
};

struct InfoOptions {
  std::string scene;
  std::vector<std::string> sets;  // --set and the render shorthands (--res, --spp, --up, ...)
  std::vector<std::string> searchPaths;
  bool strict = false;
  bool allowOutside = false;    // --allow-outside: reads may leave the scene's folders
  bool json = false;            // --json: the report as one JSON document (docs/info-schema.json)
  std::string output, preview;  // -o and --preview as `illum render` would take them
  bool noPreview = false;
};

struct CompareOptions {
  CompareFilesRequest request;  // the images, the modes and the output images
  std::string json;             // --json FILE ("-": standard output)
  std::string junit;            // --junit FILE
  bool quiet = false;
};

// `illum compare`'s flags (app/compare_command.cpp): what CLI11 cannot put straight into
// CompareOptions, resolved by finishCompareOptions() after parsing ("" or a usage error).
struct CompareCliState {
  std::string channels, toneMapper = "aces";
  std::vector<double> flipExposure;
  bool thresholdGiven = false;
  CLI::App* command = nullptr;
};
CLI::App* addCompareCommand(CLI::App& app, CompareOptions& options, CompareCliState& state);
std::string finishCompareOptions(CompareOptions& options, CompareCliState& state);

// `illum test DIR` (app/test_command.cpp, the engine in app/golden_suite.h).
struct TestOptions {
  std::string scenes;      // DIR
  std::string references;  // --references (the split layout)
  std::string filter;      // --filter REGEX
  bool update = false;     // --update
  int jobs = 1;            // --jobs
  int threads = 0;         // --threads (all of them, shared by the jobs)
  std::string junit;       // --junit FILE
  std::string report;      // --report DIR
  bool quiet = false;
};
CLI::App* addTestCommand(CLI::App& app, TestOptions& options);

struct LookdevOptions {
  std::string library;                 // LIB.mtl
  std::vector<std::string> materials;  // --material (default: every material of the library)
  std::string output;                  // -o sheet.exr (default: <library stem>-lookdev.exr)
  std::string preview;                 // --preview sheet.png (default: the EXR's name, .png)
  std::vector<std::string> sweeps;     // --sweep KEY=V1,V2,... (at most two)
  int turntable = 0;                   // --turntable N frames
  int width = 512, height = 512, spp = 64, maxDepth = 16, threads = 0;
  uint32_t seed = 0;
  int columns = 0;  // --columns (0: automatic)
  bool quiet = false;
  ProgressMode progress = ProgressMode::Auto;
  bool closeup = false, check = false, noGround = false, noLabels = false;
  std::string ball = "shaderball";
  std::string env;  // --env FILE.exr|.hdr (default: the generated studio)
  float envRotation = 0, envIntensity = 1;
  std::string policy = "physical";
  bool watch = false;
  int serve = -1;  // --serve PORT (0: any free port)
  std::string bind = "127.0.0.1";
  int maxUpdates = 0;  // --max-updates N: --watch/--serve end after N renders
  std::vector<std::string> searchPaths;
  bool allowOutside = false;
  std::string commandLine;
};

int runRender(const RenderOptions& options);
int runLookdev(const LookdevOptions& options);
int runInfo(const InfoOptions& options);
int runCompare(const CompareOptions& options);
int runMerge(const MergeOptions& options);
int runTest(const TestOptions& options);
int runFarmSlurm(const FarmSlurmOptions& options);
int runFarmStatus(const FarmStatusOptions& options);

}  // namespace illum
