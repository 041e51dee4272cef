// Golden images through `illum test`'s own engine (app/golden_suite.h): every
// reference_images/<name>/<name>.json is a case whose scene lives under scenes/ (the split
// layout, as `illum test scenes --references reference_images`); the scene is rendered with the
// note's overrides, the reference's own seed and spp, and judged by judgeGoldenCase().
//
// Regenerate references (and say why in the commit):
//   build/bin/illum test scenes --references reference_images --update --filter '^NAME$'
// or ILLUM_UPDATE_REFERENCES=1 ctest --test-dir build -R Golden
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>

#include "app/golden_suite.h"
#include "film/compare.h"
#include "test_scene.h"

namespace illum {

// Keeps ctest's test names short: the case name instead of a byte dump.
void PrintTo(const GoldenCase& c, std::ostream* os) { *os << c.name; }

namespace {

namespace fs = std::filesystem;

GoldenLayout ourLayout() {
  return {fs::path(ILLUM_SOURCE_DIR) / "scenes", fs::path(ILLUM_SOURCE_DIR) / "reference_images"};
}

std::vector<GoldenCase> discover() { return discoverGoldenCases(ourLayout(), false); }

bool updating() {
  const char* update = std::getenv("ILLUM_UPDATE_REFERENCES");
  return update && *update == '1';
}

// `reference` with R, G, B of the pixels where `mask` holds scaled by `factor`.
ChannelImage scaled(const ChannelImage& reference, const std::vector<bool>& mask, float factor) {
  ChannelImage out = reference;
  for (const char* n : {"R", "G", "B"}) {
    const int c = out.find(n);
    for (size_t p = 0; p < out.pixels(); ++p)
      if (mask[p]) out.planes[size_t(c)][p] *= factor;
  }
  return out;
}

class Golden : public ::testing::TestWithParam<GoldenCase> {};

// The render matches its reference, and the same comparison fails once any one material region
// of the reference (from the render's materialid AOV), or the whole image (a light), is 2%
// brighter or darker.
TEST_P(Golden, MatchesReferenceAndSeesATwoPercentChange) {
  const GoldenCase& c = GetParam();
  ASSERT_EQ(c.error, "");
  if (updating()) {
    GoldenCaseResult r = runGoldenCase(c, true, 0, false);
    ASSERT_EQ(r.error, "");
    GTEST_SKIP() << "reference regenerated: " << c.reference;
  }
  GoldenCaseResult r = runGoldenCase(c, false, 0, true);
  ASSERT_EQ(r.error, "");
  std::string reasons;
  for (const std::string& reason : r.verdict.reasons) reasons += "\n  " + reason;
  EXPECT_EQ(r.verdict.outcome, CompareOutcome::Pass) << c.name << reasons;
  EXPECT_EQ(r.render.invalidSamples, 0u);
  EXPECT_TRUE(r.verdict.newWarnings.empty());

  const int ids = r.render.image.find("materialid");
  ASSERT_GE(ids, 0);
  std::map<int, std::vector<bool>> regions;
  const size_t n = r.reference.pixels();
  for (size_t p = 0; p < n; ++p) {
    auto& mask = regions[int(r.render.image.planes[size_t(ids)][p])];
    mask.resize(n, false);
    mask[p] = true;
  }
  regions[-1] = std::vector<bool>(n, true);  // every pixel: a light 2% stronger
  const int red = r.reference.find("R"), green = r.reference.find("G"),
            blue = r.reference.find("B");
  for (const auto& [id, mask] : regions) {
    // A region the reference shows black (nothing in view there) has no brightness to change.
    double sum = 0;
    for (size_t p = 0; p < n; ++p)
      if (mask[p])
        for (int ch : {red, green, blue}) sum += r.reference.planes[size_t(ch)][p];
    if (sum == 0) continue;
    // The statistical case is rendered with another seed at fewer spp: its block means see a
    // 2% change of the whole image (a light), not of every small region under its noise.
    if (c.mode == GoldenMode::Statistical && id >= 0) continue;
    const std::string name = id < 0    ? "(whole image)"
                             : id == 0 ? "(background)"
                                       : r.render.materialNames.at(size_t(id - 1));
    const size_t pixels = size_t(std::count(mask.begin(), mask.end(), true));
    for (float factor : {1.02f, 0.98f}) {
      const GoldenVerdict v = judgeGoldenCase(c, scaled(r.reference, mask, factor), r.render);
      EXPECT_EQ(v.outcome, CompareOutcome::Fail)
          << c.name << ": " << name << " (" << pixels << " pixels) x " << factor << " passed";
      if (factor > 1)
        std::cout << c.name << ": " << name << " x1.02 (" << pixels
                  << " px): " << outcomeName(v.outcome) << ", "
                  << (v.comparison.thresholds ? v.comparison.thresholds->failedPixels : 0)
                  << " pixels over fail, largest region change " << 100 * v.worstRegionChange
                  << "%\n";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, Golden, ::testing::ValuesIn(discover()), [](const auto& info) {
  std::string n = info.param.name;
  for (char& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
});

// Discovery of our own folders finds every reference, each with its note, and no scene without
// a reference.
TEST(GoldenSuite, EveryReferenceHasItsNoteAndEverySceneAReference) {
  const auto cases = discover();
  EXPECT_GE(cases.size(), 16u);
  for (const auto& c : cases) EXPECT_EQ(c.error, "") << c.name;
}

// A reference folder without its JSON is an error, not a skip; with --update it becomes a case
// that gets the default note.
TEST(GoldenSuite, AReferenceFolderWithoutItsNoteIsAnError) {
  testing::TempDir dir;
  dir.write("scenes/a/a.toml", "obj = \"a.obj\"\n");
  dir.write("scenes/a/a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  dir.write("refs/a/a.exr", "not really");
  const GoldenLayout layout{dir.path() / "scenes", dir.path() / "refs"};
  auto cases = discoverGoldenCases(layout, false);
  ASSERT_EQ(cases.size(), 1u);
  EXPECT_NE(cases[0].error.find("has no note a.json"), std::string::npos) << cases[0].error;
  cases = discoverGoldenCases(layout, true);
  ASSERT_EQ(cases.size(), 1u);
  EXPECT_EQ(cases[0].error, "");
  EXPECT_FALSE(std::isnan(cases[0].regionTolerance));  // the default tolerances apply
}

}  // namespace
}  // namespace illum
