// Replays every input in tests/fuzz/regressions/<target>/ through that fuzz target's entry
// point (tests/fuzz/fuzz_*.cpp, compiled here without libFuzzer), so what the fuzzers once
// found is checked by the normal build and its compiler too. A regression crashes this test
// (or a sanitizer build stops it); the entry points also check their properties and abort.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

#include "fuzz_support.h"

namespace illum::fuzz {
namespace {

namespace fs = std::filesystem;
using Entry = int (*)(const uint8_t*, size_t);

const std::map<std::string, Entry>& targets() {
  static const std::map<std::string, Entry> t{{"obj", fuzzObj},
                                              {"mtl", fuzzMtl},
                                              {"texture_options", fuzzTextureOptions},
                                              {"rfl", fuzzRfl},
                                              {"scene_file", fuzzSceneFile},
                                              {"scene_folder", fuzzSceneFolder}};
  return t;
}

const fs::path kRegressions = fs::path(ILLUM_SOURCE_DIR) / "tests/fuzz/regressions";

TEST(FuzzReplay, EveryRegressionFolderIsATarget) {
  ASSERT_TRUE(fs::is_directory(kRegressions));
  for (const auto& e : fs::directory_iterator(kRegressions))
    EXPECT_TRUE(targets().count(e.path().filename().string())) << e.path();
}

class Replay : public ::testing::TestWithParam<std::string> {};

TEST_P(Replay, RegressionInputsRunCleanly) {
  const fs::path dir = kRegressions / GetParam();
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no regression inputs for " << GetParam();
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    const std::string data{std::istreambuf_iterator<char>(in), {}};
    SCOPED_TRACE(e.path().string());
    EXPECT_EQ(targets().at(GetParam())(reinterpret_cast<const uint8_t*>(data.data()), data.size()),
              0);
    ++n;
  }
  EXPECT_GT(n, 0u);
}

INSTANTIATE_TEST_SUITE_P(Targets, Replay,
                         ::testing::Values("obj", "mtl", "texture_options", "rfl", "scene_file",
                                           "scene_folder"));

}  // namespace
}  // namespace illum::fuzz
