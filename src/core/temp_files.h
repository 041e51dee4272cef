// Temporary files that must not outlive the process, however it ends (reliability issue,
// defect 6): writers register the temporary they are filling, and the handler of the
// termination signals (SIGINT, SIGTERM, SIGHUP, SIGQUIT) unlinks every registered file before
// the process dies with the signal's default action. The registry is a fixed set of slots and
// the handler calls only unlink(), so it is async-signal-safe.
#pragma once

#include <atomic>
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

bool gracefulSignal(int signal);

// While one is alive, the first SIGINT, SIGTERM or SIGHUP only raises its flag (a render then
// finishes the work in flight and writes what it has); a second one, or SIGQUIT, removes the
// registered temporaries and dies as before. One at a time per process.
class GracefulInterrupt {
 public:
  GracefulInterrupt();
  ~GracefulInterrupt();
  GracefulInterrupt(const GracefulInterrupt&) = delete;
  GracefulInterrupt& operator=(const GracefulInterrupt&) = delete;

  const std::atomic<bool>& requested() const { return requested_; }
  int signal() const { return signal_.load(); }  // the signal that raised it, 0 = none

 private:
  std::atomic<bool> requested_{false};
  std::atomic<int> signal_{0};
  friend bool gracefulSignal(int);
};

}  // namespace illum
