#include "core/temp_files.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>

namespace illum {

namespace {

constexpr int kSlots = 32;
constexpr size_t kMaxPath = 4096;

// state: 0 free, 1 being filled, 2 holds a path to remove.
struct Slot {
  std::atomic<int> state{0};
  bool prefix = false;
  char path[kMaxPath];
};
Slot slots[kSlots];

// Removes the files of `path`'s directory whose names start with path's name. System calls
// only (open, getdents64, unlinkat, close): async-signal-safe, unlike opendir/readdir.
void removePrefixed(const char* path) {
  const char* slash = std::strrchr(path, '/');
  char dir[kMaxPath] = ".";
  const char* base = path;
  if (slash) {
    const size_t n = slash == path ? 1 : size_t(slash - path);  // "/name": the root
    std::memcpy(dir, path, n);
    dir[n] = '\0';
    base = slash + 1;
  }
  const size_t baseLen = std::strlen(base);
  if (baseLen == 0) return;
  const int fd = ::open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  alignas(8) char buf[4096];
  for (;;) {
    const long n = ::syscall(SYS_getdents64, fd, buf, sizeof buf);
    if (n <= 0) break;
    for (long off = 0; off < n;) {
      // struct linux_dirent64: ino (8), off (8), reclen (2), type (1), name.
      unsigned short reclen;
      std::memcpy(&reclen, buf + off + 16, sizeof reclen);
      const char* name = buf + off + 19;
      if (std::strncmp(name, base, baseLen) == 0) ::unlinkat(fd, name, 0);
      off += reclen;
    }
  }
  ::close(fd);
}

void removeTemporariesAndDie(int signal) {
  for (Slot& s : slots) {
    if (s.state.load(std::memory_order_acquire) != 2) continue;
    if (s.prefix)
      removePrefixed(s.path);
    else
      ::unlink(s.path);
  }
  std::signal(signal, SIG_DFL);
  std::raise(signal);
}

std::atomic<GracefulInterrupt*> graceful{nullptr};

void onTerminationSignal(int signal) {
  if (signal != SIGQUIT && gracefulSignal(signal)) return;
  removeTemporariesAndDie(signal);
}

}  // namespace

// True (the process lives on) only for the first signal while a GracefulInterrupt lives.
// Lock-free atomics only: async-signal-safe.
bool gracefulSignal(int signal) {
  GracefulInterrupt* g = graceful.load();
  if (!g || g->requested_.exchange(true)) return false;
  g->signal_.store(signal);
  return true;
}

GracefulInterrupt::GracefulInterrupt() {
  installTemporaryFileCleanup();
  graceful.store(this);
}

GracefulInterrupt::~GracefulInterrupt() { graceful.store(nullptr); }

void installTemporaryFileCleanup() {
  static std::atomic<bool> installed{false};
  if (installed.exchange(true)) return;
  struct sigaction action {};
  action.sa_handler = onTerminationSignal;
  sigemptyset(&action.sa_mask);
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) sigaddset(&action.sa_mask, s);
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) ::sigaction(s, &action, nullptr);
}

namespace {

int addToOwnRegistry(const char* path, bool prefix) {
  const size_t n = std::strlen(path);
  if (n >= kMaxPath) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (!slots[i].state.compare_exchange_strong(expected, 1, std::memory_order_acq_rel)) continue;
    std::memcpy(slots[i].path, path, n + 1);
    slots[i].prefix = prefix;
    slots[i].state.store(2, std::memory_order_release);
    return i;
  }
  return -1;
}

void releaseFromOwnRegistry(int slot) {
  if (slot >= 0 && slot < kSlots) slots[slot].state.store(0, std::memory_order_release);
}

// The registry guards use: this copy's, unless another copy's was handed over.
std::atomic<int (*)(const char*, bool)> registryAdd{addToOwnRegistry};
std::atomic<void (*)(int)> registryRelease{releaseFromOwnRegistry};

}  // namespace

TemporaryFileRegistry temporaryFileRegistry() { return {addToOwnRegistry, releaseFromOwnRegistry}; }

void useTemporaryFileRegistry(const TemporaryFileRegistry& registry) {
  if (!registry.add || !registry.release) return;
  registryRelease.store(registry.release);
  registryAdd.store(registry.add);
}

TemporaryFileGuard::TemporaryFileGuard(const std::filesystem::path& path, bool prefix)
    : release_(registryRelease.load()) {
  slot_ = registryAdd.load()(path.c_str(), prefix);
}

TemporaryFileGuard::~TemporaryFileGuard() {
  if (slot_ >= 0) release_(slot_);
}

}  // namespace illum
