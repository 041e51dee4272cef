// `illum` command line: subcommands render, info, compare (DESIGN.md §9).
#pragma once

namespace illum {

// Exit codes (README): 0 success, 1 usage error, 2 scene/asset load error, 3 render failure,
// 4 output write error.
enum ExitCode : int { kExitOk = 0, kExitUsage = 1, kExitLoad = 2, kExitRender = 3, kExitWrite = 4 };

int runCli(int argc, char** argv);

}  // namespace illum
