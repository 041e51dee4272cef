// Temporary files that must not outlive the process, however it ends (reliability issue,
// defect 6): writers register the temporary they are filling, and the handler of the
// termination signals (SIGINT, SIGTERM, SIGHUP, SIGQUIT) unlinks every registered file before
// the process dies with the signal's default action. The registry is a fixed set of slots and
// the handler calls only unlink(), so it is async-signal-safe.
#pragma once

#include <filesystem>

namespace illum {

// Installs the handler (once per process; later calls do nothing).
void installTemporaryFileCleanup();

// Registers `path` for the guard's lifetime. If every slot is taken the file is simply not
// guarded (a signal could then leave it behind).
class TemporaryFileGuard {
 public:
  explicit TemporaryFileGuard(const std::filesystem::path& path);
  ~TemporaryFileGuard();
  TemporaryFileGuard(const TemporaryFileGuard&) = delete;
  TemporaryFileGuard& operator=(const TemporaryFileGuard&) = delete;

 private:
  int slot_ = -1;
};

}  // namespace illum
