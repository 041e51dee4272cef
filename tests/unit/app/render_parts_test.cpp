// The parts of a render: --tile's documented grid, --crop's and --samples' checks.
#include "app/render_parts.h"

#include <gtest/gtest.h>

namespace illum {
namespace {

TEST(RenderParts, TilesFormTheDocumentedGridAndCoverTheImageOnce) {
  PixelRegion r;
  ASSERT_EQ(tileRegion("0/2", 101, 51, r), "");
  EXPECT_EQ(r, (PixelRegion{0, 0, 101, 25}));  // 2 tiles: top and bottom halves
  ASSERT_EQ(tileRegion("1/2", 101, 51, r), "");
  EXPECT_EQ(r, (PixelRegion{0, 25, 101, 51}));
  ASSERT_EQ(tileRegion("3/6", 100, 90, r), "");  // 6 = 2 columns x 3 rows, row by row
  EXPECT_EQ(r, (PixelRegion{50, 30, 100, 60}));
  for (int n : {1, 2, 3, 4, 6, 7, 9, 12, 16}) {
    std::vector<int> covered(37 * 23, 0);
    for (int k = 0; k < n; ++k) {
      ASSERT_EQ(tileRegion(std::to_string(k) + "/" + std::to_string(n), 37, 23, r), "");
      EXPECT_FALSE(r.empty());
      for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) ++covered[size_t(y * 37 + x)];
    }
    for (int c : covered) ASSERT_EQ(c, 1) << n << " tiles";
  }
  for (const char* bad : {"2/2", "-1/2", "1", "a/b", "1/0", "0/2x"})
    EXPECT_NE(tileRegion(bad, 100, 100, r), "") << bad;
  EXPECT_NE(tileRegion("0/9", 2, 2, r), "") << "more tiles than pixels";
}

TEST(RenderParts, CropIsHalfOpenAndInside) {
  PixelRegion r;
  EXPECT_EQ(cropRegion({0, 0, 64, 48}, 64, 48, r), "");
  EXPECT_EQ(r, (PixelRegion{0, 0, 64, 48}));
  EXPECT_EQ(cropRegion({10, 5, 11, 6}, 64, 48, r), "");
  EXPECT_EQ(r.pixels(), 1u);
  EXPECT_NE(cropRegion({10, 5, 10, 6}, 64, 48, r), "");  // empty
  EXPECT_NE(cropRegion({0, 0, 65, 48}, 64, 48, r), "");  // outside
  EXPECT_NE(cropRegion({-1, 0, 5, 5}, 64, 48, r), "");
}

TEST(RenderParts, SampleRangesAreHalfOpen) {
  uint32_t a = 0, b = 0;
  EXPECT_EQ(sampleRange("0:64", a, b), "");
  EXPECT_EQ(a, 0u);
  EXPECT_EQ(b, 64u);
  EXPECT_EQ(sampleRange("63:64", a, b), "");
  for (const char* bad : {"5:5", "6:5", ":4", "4", "0:99999999", "-1:3", "1:2:3"})
    EXPECT_NE(sampleRange(bad, a, b), "") << bad;
}

TEST(RenderParts, IdentityMismatchNamesTheField) {
  CheckpointFields stored{{"seed", "1"},
                          {"version", "0.1.0"},
                          {"region", "0 0 4 4"},
                          {"samples", "0 16"},
                          {"complete", "true"}};
  CheckpointFields wanted = stored;
  wanted.erase("complete");
  EXPECT_EQ(identityMismatch(stored, wanted, true), "");
  wanted["samples"] = "0 64";  // more samples: may be resumed
  EXPECT_EQ(identityMismatch(stored, wanted, true), "");
  wanted["samples"] = "8 64";
  EXPECT_NE(identityMismatch(stored, wanted, true).find("sample range"), std::string::npos);
  EXPECT_EQ(identityMismatch(stored, wanted, false), "") << "merges ignore the part";
  wanted = stored;
  wanted["seed"] = "2";
  const std::string why = identityMismatch(stored, wanted, false);
  EXPECT_NE(why.find("seed is 1"), std::string::npos) << why;
}

}  // namespace
}  // namespace illum
