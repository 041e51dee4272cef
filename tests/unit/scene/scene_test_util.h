// Helpers shared by the scene tests: temporary directories and diagnostic queries.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "core/diagnostics.h"

namespace illum::test {

// A fresh directory under the system temp dir, removed with everything in it.
class TempDir {
 public:
  explicit TempDir(std::string_view tag) {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("illum-scene-" + std::string(tag) + "-" + std::to_string(::getpid()) + "-" +
             std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path write(const std::string& name, std::string_view content) const {
    std::filesystem::path p = path_ / name;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }

 private:
  std::filesystem::path path_;
};

// Number of warnings at `line` (0 = any line) whose message contains `text`.
inline int countWarnings(const Diagnostics& d, int line, std::string_view text) {
  int n = 0;
  for (const auto& w : d.all())
    if (w.severity == Severity::Warning && (line == 0 || w.line == line) &&
        w.message.find(text) != std::string::npos)
      ++n;
  return n;
}

inline bool hasWarning(const Diagnostics& d, int line, std::string_view text) {
  return countWarnings(d, line, text) > 0;
}

}  // namespace illum::test
