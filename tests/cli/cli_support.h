// Running the illum binary from tests: a command's exit code and output, or a child process
// to signal.
#pragma once

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

namespace illum {

namespace cli_support {
namespace fs = std::filesystem;
struct CommandResult {
  int code = -1;
  std::string output;  // stdout and stderr
};

// `env`: variable assignments for the command, e.g. "LD_DEBUG=files".
inline CommandResult runWith(const std::string& env, const std::string& args,
                             const fs::path& cwd = {}) {
  std::string cmd = (cwd.empty() ? "" : "cd '" + cwd.string() + "' && ") + env + " '" +
                    std::string(ILLUM_BINARY) + "' " + args + " 2>&1 </dev/null";
  CommandResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline CommandResult run(const std::string& args, const fs::path& cwd = {}) {
  return runWith("", args, cwd);
}

// Starts `illum ARGS...` in `cwd` as a child process (stderr discarded) and returns its pid,
// for tests that signal or race a running render.
template <typename... Args>
pid_t spawnIllum(const fs::path& cwd, Args... args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::chdir(cwd.c_str()) != 0) ::_exit(126);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 2);
    ::execl(ILLUM_BINARY, ILLUM_BINARY, args..., static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

}  // namespace cli_support

}  // namespace illum
