#include "film/statistical_test.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "film/significance.h"

namespace illum {
namespace {

TEST(Significance, KnownPValues) {
  EXPECT_NEAR(twoSidedPValue(1.959963985, INFINITY), 0.05, 1e-9);
  EXPECT_NEAR(twoSidedPValue(-2.575829304, INFINITY), 0.01, 1e-9);
  // Student's t: two-sided 5 % points for 10 and 3 degrees of freedom.
  EXPECT_NEAR(twoSidedPValue(2.228138852, 10), 0.05, 1e-8);
  EXPECT_NEAR(twoSidedPValue(3.182446305, 3), 0.05, 1e-8);
  EXPECT_NEAR(twoSidedPValue(0.0, 5), 1.0, 1e-12);
  EXPECT_EQ(twoSidedPValue(NAN, 5), 0.0);
  // Šidák: 1 - (1 - 0.01)^(1/1000).
  EXPECT_NEAR(sidakAlpha(0.01, 1000), 1.00503e-5, 1e-9);
  EXPECT_EQ(sidakAlpha(0.01, 1), 0.01);
}

// A render-like image: mean mu per pixel with Gaussian noise of relative sd `noise` on the
// pixel mean, and the variance layer that goes with it.
ChannelImage noisyRender(int w, int h, double noise, unsigned seed, double quarterScale = 1.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  ChannelImage img;
  img.width = w, img.height = h;
  for (const char* name : {"R", "G", "B"}) {
    std::vector<float> mean(size_t(w) * size_t(h)), var(mean.size());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        double mu = 0.3 + 0.4 * double(x) / w;
        if (x < w / 2 && y < h / 2) mu *= quarterScale;
        const size_t i = size_t(y) * size_t(w) + size_t(x);
        const double sd = noise * mu;
        mean[i] = float(mu + sd * n01(rng));
        var[i] = float(sd * sd);
      }
    img.addChannel(name, std::move(mean));
    img.addChannel(std::string("variance.") + name, std::move(var));
  }
  img.samplesPerPixel = 0;  // exact variances: normal statistics
  return img;
}

TEST(StatisticalTest, AnotherNoisyRenderPasses) {
  ChannelImage ref = noisyRender(64, 64, 0.1, 1), test = noisyRender(64, 64, 0.1, 2);
  StatisticalReference sref;
  ASSERT_EQ(statisticalReferenceFromVariance(ref, sref), "");
  EXPECT_EQ(sref.channels, (std::vector<std::string>{"R", "G", "B"}));
  StatisticalResult r = statisticalCompare(sref, test, {});
  EXPECT_EQ(r.outcome, CompareOutcome::Pass) << r.message;
  EXPECT_EQ(r.scales.size(), 7u);  // pixels, then blocks of 2, 4, 8, 16, 32, 64
  EXPECT_EQ(r.tests, size_t(3 * (4096 + 1024 + 256 + 64 + 16 + 4 + 1)));
  EXPECT_NEAR(r.perTestAlpha, sidakAlpha(0.01, r.tests), 1e-15);
  size_t total = 0;
  for (size_t v : r.pValueHistogram) total += v;
  EXPECT_EQ(total, 3u * 4096u);
  // Under the null hypothesis the p-values are uniform: each tenth near 10 %.
  for (size_t v : r.pValueHistogram) EXPECT_NEAR(double(v) / double(total), 0.1, 0.02);
  EXPECT_NEAR(r.medianRelativeNoise, 0.1, 0.01);
}

// 3 % brighter over a quarter of the image under 10 % pixel noise: no pixel test can tell, the
// block means do.
TEST(StatisticalTest, SmallChangeOverAQuarterFailsThroughTheBlocks) {
  ChannelImage ref = noisyRender(64, 64, 0.1, 1), test = noisyRender(64, 64, 0.1, 2, 1.03);
  StatisticalReference sref;
  ASSERT_EQ(statisticalReferenceFromVariance(ref, sref), "");
  StatisticalResult r = statisticalCompare(sref, test, {});
  EXPECT_EQ(r.outcome, CompareOutcome::Fail) << r.message;
  EXPECT_LE(r.scales[0].failedBlocks, r.scales[0].allowedBlocks);  // the per-pixel test passes
  bool blockFailed = false;
  for (const auto& s : r.scales) blockFailed = blockFailed || s.failedBlocks > s.allowedBlocks;
  EXPECT_TRUE(blockFailed);
  EXPECT_EQ(r.failureMap[size_t(5) * 64 + 5], 1);    // inside the failing quarter
  EXPECT_EQ(r.failureMap[size_t(60) * 64 + 60], 0);  // far from it
}

TEST(StatisticalTest, PairOfReferencesGivesMeanAndVariance) {
  ChannelImage a = noisyRender(64, 64, 0.1, 1), b = noisyRender(64, 64, 0.1, 3);
  // Without variance layers, from their difference.
  ChannelImage a3, b3;
  ASSERT_EQ(selectChannels(a, {"R", "G", "B"}, a3), "");
  ASSERT_EQ(selectChannels(b, {"R", "G", "B"}, b3), "");
  StatisticalReference sref;
  ASSERT_EQ(statisticalReferenceFromPair(a3, b3, sref), "");
  EXPECT_EQ(sref.varianceDof, 25);
  ChannelImage fresh = noisyRender(64, 64, 0.1, 2), changed = noisyRender(64, 64, 0.1, 2, 1.03);
  ChannelImage fresh3, changed3;
  selectChannels(fresh, {"R", "G", "B"}, fresh3);
  selectChannels(changed, {"R", "G", "B"}, changed3);
  StatisticalResult pass = statisticalCompare(sref, fresh3, {});
  EXPECT_EQ(pass.outcome, CompareOutcome::Pass) << pass.message;
  // (The test, made as the pair was, joins their variance estimate.)
  EXPECT_EQ(pass.testVariance.rfind("pooled", 0), 0u) << pass.testVariance;
  EXPECT_EQ(statisticalCompare(sref, changed3, {}).outcome, CompareOutcome::Fail);
}

TEST(StatisticalTest, NeedsAVarianceAndSameSize) {
  ChannelImage plain = noisyRender(8, 8, 0.1, 1), rgb;
  selectChannels(plain, {"R", "G", "B"}, rgb);
  StatisticalReference sref;
  EXPECT_NE(statisticalReferenceFromVariance(rgb, sref), "");
  ASSERT_EQ(statisticalReferenceFromVariance(plain, sref), "");
  EXPECT_EQ(statisticalCompare(sref, noisyRender(8, 4, 0.1, 2), {}).outcome,
            CompareOutcome::NotComparable);
  // A NaN fails its pixel.
  ChannelImage bad = noisyRender(8, 8, 0.1, 2);
  bad.planes[0][3] = NAN;
  StatisticalOptions strict;
  strict.allowedFailFraction = 0;
  StatisticalResult r = statisticalCompare(sref, bad, strict);
  EXPECT_EQ(r.failedPixels, 1u);
  EXPECT_EQ(r.outcome, CompareOutcome::Fail);
}

}  // namespace
}  // namespace illum
