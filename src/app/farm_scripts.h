// The batch scripts `illum farm slurm` submits (and prints with --dry-run): one job array whose
// task i renders part i with `illum render ... --resume` into the work directory (a requeued
// task goes on from its checkpoint), and one merge job. Every path and argument is quoted so
// that the programs get it exactly as given (app/shell_quote.h).
#pragma once

#include <string>
#include <vector>

#include "app/farm_plan.h"

namespace illum {

// Both scripts start with #SBATCH lines for the job's name, its log in <work dir>/logs, the
// directory the farm was started from, and the plan's sbatch settings.
std::string partsScript(const FarmPlan& plan, const std::vector<int>& parts);
std::string mergeScript(const FarmPlan& plan);

// The command lines that submit the two scripts, as a user would type them (--dry-run shows
// them; the farm runs the same through execvp).
std::vector<std::string> sbatchPartsCommand(const std::string& script);
std::vector<std::string> sbatchMergeCommand(const std::string& script, const std::string& after);

}  // namespace illum
