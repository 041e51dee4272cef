#include "core/temp_files.h"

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
  char path[kMaxPath];
};
Slot slots[kSlots];

void removeTemporariesAndDie(int signal) {
  for (Slot& s : slots)
    if (s.state.load(std::memory_order_acquire) == 2) ::unlink(s.path);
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

TemporaryFileGuard::TemporaryFileGuard(const std::filesystem::path& path) {
  const std::string& p = path.native();
  if (p.size() >= kMaxPath) return;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (!slots[i].state.compare_exchange_strong(expected, 1, std::memory_order_acq_rel)) continue;
    std::memcpy(slots[i].path, p.c_str(), p.size() + 1);
    slots[i].state.store(2, std::memory_order_release);
    slot_ = i;
    return;
  }
}

TemporaryFileGuard::~TemporaryFileGuard() {
  if (slot_ >= 0) slots[slot_].state.store(0, std::memory_order_release);
}

}  // namespace illum
