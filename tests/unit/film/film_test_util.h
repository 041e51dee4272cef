// Shared helpers for the film/colour tests: a scratch directory per test (testing::TempDir),
// removed afterwards.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "temp_dir.h"

namespace illum::test {

class ScratchDir : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::make_unique<testing::TempDir>(std::string("film-") + info->test_suite_name() + "-" +
                                              info->name());
  }
  void TearDown() override { dir_.reset(); }
  const std::filesystem::path& dir() const { return dir_->path(); }

  // Names of every entry in a directory (hidden temporaries included).
  static std::vector<std::string> entries(const std::filesystem::path& d) {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(d))
      names.push_back(e.path().filename().string());
    return names;
  }
  // True if any hidden ".<name>.tmp-*" file is left in `d`.
  static bool hasTemporary(const std::filesystem::path& d) {
    for (const auto& n : entries(d))
      if (n.find(".tmp-") != std::string::npos) return true;
    return false;
  }

 private:
  std::unique_ptr<testing::TempDir> dir_;
};

}  // namespace illum::test
