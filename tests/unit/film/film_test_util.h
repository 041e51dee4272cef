// Shared helpers for the film/colour tests: a scratch directory per test, removed afterwards.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

namespace illum::test {

class ScratchDir : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ =
        std::filesystem::temp_directory_path() / ("illum-film-" + std::to_string(::getpid()) + "-" +
                                                  info->test_suite_name() + "-" + info->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  const std::filesystem::path& dir() const { return dir_; }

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
  std::filesystem::path dir_;
};

}  // namespace illum::test
