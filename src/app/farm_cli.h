// The `illum farm` subcommands' command line (README, Rendering on a cluster).
#pragma once

#include <CLI/CLI.hpp>
#include <memory>

namespace illum {

struct FarmCli;

// Adds `farm slurm` and `farm status` to `app`. The returned state lives as long as `app`
// is parsed and run.
std::shared_ptr<FarmCli> addFarmCommands(CLI::App& app);

// After parsing: runs the farm subcommand that was given and returns its exit code, or -1 when
// `farm` was not on the command line.
int runFarmCommand(FarmCli& farm);

}  // namespace illum
