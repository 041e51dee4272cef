// Running another program (sbatch, squeue, ...) without a shell: arguments go to execvp as
// they are, so nothing in them is interpreted.
#pragma once

#include <string>
#include <vector>

namespace illum {

struct ProcessResult {
  int exitCode = -1;     // the program's exit status; 127 when it could not be started,
                         // 128 + signal when a signal ended it
  std::string out, err;  // everything it wrote to stdout and stderr
  bool started() const { return exitCode != 127 || !err.empty() || !out.empty(); }
};

// Runs argv[0] (searched in PATH) with argv, stdin from /dev/null, and waits for it.
ProcessResult runProcess(const std::vector<std::string>& argv);

// Whether `program` is found in PATH (or is a path to an executable file).
bool programAvailable(const std::string& program);

}  // namespace illum
