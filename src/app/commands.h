// The subcommands. Each returns an ExitCode (app/cli.h).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "app/progress.h"
#include "film/compare.h"

namespace illum {

struct RenderOptions {
  std::string scene;
  std::string output;             // -o
  std::string preview;            // --preview
  std::vector<std::string> sets;  // --set, then the shorthands appended in order
  std::vector<std::string> searchPaths;
  bool strict = false;
  bool quiet = false;
  bool half = false;
  bool allowOutside = false;  // --allow-outside: reads and scene-file outputs may leave the
                              // scene's folders
  ProgressMode progress = ProgressMode::Auto;
  std::string commandLine;
};

struct InfoOptions {
  std::string scene;
  std::vector<std::string> sets;
  std::vector<std::string> searchPaths;
  bool strict = false;
  bool allowOutside = false;  // --allow-outside: reads may leave the scene's folders
};

struct CompareOptions {
  std::string reference, test, diff;
  CompareThresholds thresholds;
  bool quiet = false;
};

int runRender(const RenderOptions& options);
int runInfo(const InfoOptions& options);
int runCompare(const CompareOptions& options);

}  // namespace illum
