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
};

struct FarmStatusOptions {
  std::string workDir;
};

struct InfoOptions {
  std::string scene;
  std::vector<std::string> sets;
  std::vector<std::string> searchPaths;
  bool strict = false;
  bool allowOutside = false;  // --allow-outside: reads may leave the scene's folders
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

int runRender(const RenderOptions& options);
int runInfo(const InfoOptions& options);
int runCompare(const CompareOptions& options);
int runMerge(const MergeOptions& options);
int runFarmSlurm(const FarmSlurmOptions& options);
int runFarmStatus(const FarmStatusOptions& options);

}  // namespace illum
