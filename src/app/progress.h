// Render progress on stderr (ux-conventions.md §6): a carriage-return bar with percentage,
// elapsed, ETA and samples/s on a terminal; plain periodic lines otherwise (CI logs); one JSON
// object per update for farm scripts; nothing with --quiet.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

namespace illum {

enum class ProgressMode { Auto, Bar, Lines, Json, None };

bool parseProgressMode(const std::string& text, ProgressMode* mode);

class ProgressReporter {
 public:
  ProgressReporter(ProgressMode mode, const std::atomic<uint64_t>* done, uint64_t total);
  ~ProgressReporter();
  void finish();  // prints the final state and stops the thread

  static std::string formatDuration(double seconds);

 private:
  void run();
  void print(bool final);

  ProgressMode mode_;
  const std::atomic<uint64_t>* done_;
  uint64_t total_;
  double startTime_ = 0;
  double lastLine_ = -1e9;
  int lastDecile_ = -1;
  bool finished_ = false;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::thread thread_;
};

}  // namespace illum
