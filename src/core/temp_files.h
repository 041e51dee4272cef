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
// guarded (a signal could then leave it behind). With `prefix`, `path` is a prefix instead: the
// handler removes every file in its directory whose name starts with path's last component,
// for the temporaries a library names itself (OIIO's make_texture, asked for "A.tmp.tx",
// writes "A.tmp.<random>.temp.tx" and renames it); the prefix must be unique to the writer.
class TemporaryFileGuard {
 public:
  explicit TemporaryFileGuard(const std::filesystem::path& path, bool prefix = false);
  ~TemporaryFileGuard();
  TemporaryFileGuard(const TemporaryFileGuard&) = delete;
  TemporaryFileGuard& operator=(const TemporaryFileGuard&) = delete;

 private:
  int slot_ = -1;
  void (*release_)(int);  // of the registry the slot is in
};

// The slots a TemporaryFileGuard registers in. The imaging module links its own copy of this
// file, whose slots the executable's signal handler never sees: the executable hands the
// module its registry (ImagingApi::shareTemporaryFiles), and the module's guards (the .tx
// being written during a texture conversion) then register there.
struct TemporaryFileRegistry {
  int (*add)(const char* path, bool prefix) = nullptr;  // the slot, or -1 when none is free
  void (*release)(int slot) = nullptr;
};
// This copy's own registry.
TemporaryFileRegistry temporaryFileRegistry();
// From now on this copy's guards register in `registry` (another copy's) instead.
void useTemporaryFileRegistry(const TemporaryFileRegistry& registry);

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
