#include "app/progress.h"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "app/json_stderr.h"

namespace illum {

namespace {
double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

bool parseProgressMode(const std::string& text, ProgressMode* mode) {
  if (text == "auto")
    *mode = ProgressMode::Auto;
  else if (text == "bar")
    *mode = ProgressMode::Bar;
  else if (text == "lines")
    *mode = ProgressMode::Lines;
  else if (text == "json")
    *mode = ProgressMode::Json;
  else if (text == "none")
    *mode = ProgressMode::None;
  else
    return false;
  return true;
}

std::string ProgressReporter::formatDuration(double s) {
  if (!(s >= 0) || s > 1e7) return "--:--";
  int total = int(s + 0.5);
  int h = total / 3600, m = (total / 60) % 60, sec = total % 60;
  return h ? fmt::format("{}:{:02}:{:02}", h, m, sec) : fmt::format("{:02}:{:02}", m, sec);
}

ProgressReporter::ProgressReporter(ProgressMode mode, const std::atomic<uint64_t>* done,
                                   uint64_t total)
    : mode_(mode), done_(done), total_(total) {
  if (mode_ == ProgressMode::Auto)
    mode_ = isatty(STDERR_FILENO) ? ProgressMode::Bar : ProgressMode::Lines;
  startTime_ = now();
  if (mode_ != ProgressMode::None) thread_ = std::thread([this] { run(); });
}

ProgressReporter::~ProgressReporter() { finish(); }

void ProgressReporter::finish() {
  {
    std::lock_guard lock(mutex_);
    if (finished_) return;
    finished_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (mode_ != ProgressMode::None) print(true);
}

void ProgressReporter::run() {
  std::unique_lock lock(mutex_);
  while (!finished_) {
    lock.unlock();
    print(false);
    lock.lock();
    wake_.wait_for(lock, std::chrono::milliseconds(mode_ == ProgressMode::Bar ? 250 : 500));
  }
}

void ProgressReporter::print(bool final) {
  const uint64_t done = std::min(done_->load(std::memory_order_relaxed), total_);
  const double fraction = total_ ? double(done) / double(total_) : 1.0;
  const double elapsed = now() - startTime_;
  const double rate = elapsed > 0 ? double(done) / elapsed : 0;
  const double eta = (rate > 0 && done < total_) ? double(total_ - done) / rate : 0;
  const std::string rateText = fmt::format("{:.2f} Msamples/s", rate * 1e-6);
  switch (mode_) {
    case ProgressMode::Bar: {
      constexpr int kWidth = 30;
      int filled = int(fraction * kWidth);
      std::string bar(size_t(filled), '=');
      if (filled < kWidth) bar += '>' + std::string(size_t(kWidth - filled - 1), ' ');
      std::fprintf(stderr, "\rRendering [%s] %5.1f%%  elapsed %s  ETA %s  %s ", bar.c_str(),
                   fraction * 100, formatDuration(elapsed).c_str(), formatDuration(eta).c_str(),
                   rateText.c_str());
      if (final) std::fputc('\n', stderr);
      std::fflush(stderr);
      break;
    }
    case ProgressMode::Lines: {
      // One line per 10 % (and at the end); never more often than every 2 s unless final.
      int decile = int(fraction * 10);
      if (!final && (decile == lastDecile_ || elapsed - lastLine_ < 2.0)) return;
      if (final && decile == lastDecile_ && decile == 10) return;
      lastDecile_ = decile;
      lastLine_ = elapsed;
      std::fprintf(stderr, "render: %5.1f%%  elapsed %s  ETA %s  %s\n", fraction * 100,
                   formatDuration(elapsed).c_str(), formatDuration(eta).c_str(), rateText.c_str());
      std::fflush(stderr);
      break;
    }
    case ProgressMode::Json: {
      Json e = Json::object();
      e["event"] = "progress";
      e["fraction"] = std::round(fraction * 1e4) / 1e4;
      e["samples"] = uint64_t(done);
      e["total"] = uint64_t(total_);
      e["elapsed"] = std::round(elapsed * 1e3) / 1e3;
      e["eta"] = std::round(eta * 1e3) / 1e3;
      e["samples_per_second"] = std::round(rate);
      emitEvent(e);
      break;
    }
    default:
      break;
  }
}

}  // namespace illum
