#include "film/compare.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace illum {
namespace {

ImageRGBA constant(int w, int h, float v, float a = 1.0f) {
  ImageRGBA im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = im.at(x, y);
      p[0] = p[1] = p[2] = v;
      p[3] = a;
    }
  return im;
}

CompareThresholds thresholds(double fail, double failPercent, double warn = 1e-6,
                             double warnPercent = 0) {
  CompareThresholds t;
  t.fail = fail;
  t.failPercent = failPercent;
  t.warn = warn;
  t.warnPercent = warnPercent;
  return t;
}

TEST(Compare, IdenticalImagesPassWithZeroError) {
  ImageRGBA a = constant(8, 4, 0.3f);
  CompareResult r = compareImages(a, a, {});
  EXPECT_EQ(r.outcome, CompareOutcome::Pass);
  EXPECT_EQ(r.maxError, 0.0);
  EXPECT_EQ(r.meanError, 0.0);
  EXPECT_EQ(r.rmsError, 0.0);
  EXPECT_TRUE(std::isinf(r.psnr));
  EXPECT_EQ(r.failedPixels, 0u);
  EXPECT_EQ(r.warnedPixels, 0u);
  EXPECT_EQ(r.totalPixels, 32u);
  EXPECT_NE(r.message.find("PASS"), std::string::npos) << r.message;
}

TEST(Compare, OnePixelOffFailsWithZeroFailPercent) {
  ImageRGBA a = constant(2, 2, 0.5f), b = a;
  b.at(1, 0)[1] = 0.6f;  // G off by 0.1
  CompareResult r = compareImages(a, b, thresholds(0.05, 0));
  EXPECT_EQ(r.outcome, CompareOutcome::Fail);
  EXPECT_EQ(r.failedPixels, 1u);
  EXPECT_NEAR(r.maxError, 0.1, 1e-6);
  EXPECT_EQ(r.maxX, 1);
  EXPECT_EQ(r.maxY, 0);
  EXPECT_EQ(r.maxChannel, 1);
  EXPECT_FLOAT_EQ(r.maxReference, 0.5f);
  EXPECT_FLOAT_EQ(r.maxTest, 0.6f);
  // 16 channel values, one off by 0.1.
  EXPECT_NEAR(r.meanError, 0.1 / 16, 1e-7);
  EXPECT_NEAR(r.rmsError, std::sqrt(0.01 / 16), 1e-7);
  EXPECT_NEAR(r.psnr, 20 * std::log10(1 / std::sqrt(0.01 / 16)), 1e-4);
  EXPECT_NE(r.message.find("FAILURE"), std::string::npos) << r.message;
}

TEST(Compare, FailPercentAllowsSomeFailingPixels) {
  ImageRGBA a = constant(2, 2, 0.5f), b = a;
  b.at(0, 1)[0] = 0.6f;  // 1 of 4 pixels = 25 %
  // warn as large as fail, warnpercent 50 too: a pass.
  CompareResult r = compareImages(a, b, thresholds(0.05, 50, 0.05, 50));
  EXPECT_EQ(r.outcome, CompareOutcome::Pass);
  EXPECT_EQ(r.failedPixels, 1u);
  // Default warn (1e-6, 0 %): the failing pixel still counts as warned -> Warn.
  r = compareImages(a, b, thresholds(0.05, 50));
  EXPECT_EQ(r.outcome, CompareOutcome::Warn);
  EXPECT_EQ(r.warnedPixels, 1u);
  // Exactly at the percentage is not over it; 2 of 4 = 50 % with failpercent 25 fails.
  EXPECT_EQ(compareImages(a, b, thresholds(0.05, 25, 0.05, 25)).outcome, CompareOutcome::Pass);
  b.at(1, 1)[2] = 0.7f;
  EXPECT_EQ(compareImages(a, b, thresholds(0.05, 25, 0.05, 25)).outcome, CompareOutcome::Fail);
}

TEST(Compare, WarnThresholds) {
  ImageRGBA a = constant(2, 2, 0.5f), b = a;
  b.at(0, 0)[2] = 0.52f;  // 0.02: over warn 0.01, under fail 0.05
  CompareResult r = compareImages(a, b, thresholds(0.05, 0, 0.01, 0));
  EXPECT_EQ(r.outcome, CompareOutcome::Warn);
  EXPECT_EQ(r.failedPixels, 0u);
  EXPECT_EQ(r.warnedPixels, 1u);
  EXPECT_EQ(compareImages(a, b, thresholds(0.05, 0, 0.01, 30)).outcome, CompareOutcome::Pass);
  CompareThresholds t = thresholds(0.05, 0, 0.01, 30);
  t.hardWarn = 0.015;
  EXPECT_EQ(compareImages(a, b, t).outcome, CompareOutcome::Warn);
}

TEST(Compare, HardFailOverridesFailPercent) {
  ImageRGBA a = constant(4, 4, 0.5f), b = a;
  b.at(2, 3)[0] = 0.9f;  // 0.4 off, 1 of 16 pixels
  CompareThresholds t = thresholds(0.05, 10, 1, 100);
  EXPECT_EQ(compareImages(a, b, t).outcome, CompareOutcome::Pass);
  t.hardFail = 0.3;
  EXPECT_EQ(compareImages(a, b, t).outcome, CompareOutcome::Fail);
}

TEST(Compare, AlphaIsCompared) {
  ImageRGBA a = constant(2, 2, 0.5f, 1.0f), b = constant(2, 2, 0.5f, 1.0f);
  b.at(1, 1)[3] = 0.0f;
  CompareResult r = compareImages(a, b, {});
  EXPECT_EQ(r.outcome, CompareOutcome::Fail);
  EXPECT_EQ(r.maxChannel, 3);
  EXPECT_EQ(r.maxError, 1.0);
}

TEST(Compare, SizeMismatchIsNotComparable) {
  CompareResult r = compareImages(constant(2, 2, 0), constant(2, 3, 0), {});
  EXPECT_EQ(r.outcome, CompareOutcome::NotComparable);
  EXPECT_NE(r.message.find("2x3"), std::string::npos) << r.message;
  EXPECT_EQ(static_cast<int>(r.outcome), 3);  // idiff exit code
  EXPECT_TRUE(differenceImage(constant(2, 2, 0), constant(3, 2, 0)).pixels.empty());
}

// A crop or tile (an EXR's data window from (x0, y0)) reports the image's coordinates, as idiff
// does, and only the same pixels of the image compare: they used to be compared as if both
// windows started at (0, 0), with coordinates inside the window.
TEST(Compare, DataWindowOriginGivesImageCoordinatesAndMustMatch) {
  ChannelImage a = channelImageFromRgba(constant(4, 4, 0.5f));
  a.x0 = 32, a.y0 = 40, a.displayWidth = 64, a.displayHeight = 64;
  ChannelImage b = a;
  b.planes[2][2 * 4 + 1] = 0.9f;  // data pixel (1, 2), channel B: image pixel (33, 42)
  const CompareResult r = compareImages(a, b, {});
  EXPECT_EQ(r.outcome, CompareOutcome::Fail);
  EXPECT_EQ(r.maxX, 33);
  EXPECT_EQ(r.maxY, 42);
  EXPECT_EQ(r.maxChannelName, "B");
  EXPECT_EQ(r.x0, 32);
  EXPECT_EQ(r.y0, 40);
  EXPECT_NE(r.message.find("at (33, 42) channel B"), std::string::npos) << r.message;
  const ChannelImage d = differenceImage(a, b, false);
  EXPECT_EQ(d.x0, 32);
  EXPECT_EQ(d.y0, 40);
  EXPECT_EQ(d.displayWidth, 64);

  // The same size elsewhere in the image: other pixels, not comparable, both windows named.
  const auto moved = [&](int x0, int y0) {
    ChannelImage m = a;
    m.x0 = x0, m.y0 = y0;
    return m;
  };
  for (const ChannelImage& other : {moved(0, 0), moved(32, 41)}) {
    const CompareResult n = compareImages(a, other, {});
    EXPECT_EQ(n.outcome, CompareOutcome::NotComparable) << n.message;
    EXPECT_NE(n.message.find("images differ in data window (reference [32, 36) x [40, 44), test " +
                             dataWindowText(other) + ")"),
              std::string::npos)
        << n.message;
    EXPECT_EQ(differenceImage(a, other, false).width, 0);
  }
  ChannelImage elsewhere = moved(0, 0);
  EXPECT_EQ(dataWindowText(elsewhere), "[0, 4) x [0, 4)");
  // Another size at another origin names the windows too; from (0, 0) it stays a size mismatch.
  ChannelImage smaller = channelImageFromRgba(constant(4, 2, 0.5f));
  smaller.x0 = 32, smaller.y0 = 40;
  EXPECT_NE(compareImages(a, smaller, {}).message.find("test [32, 36) x [40, 42)"),
            std::string::npos);
  smaller.x0 = smaller.y0 = 0;
  EXPECT_NE(
      compareImages(elsewhere, smaller, {}).message.find("images differ in size (4x4 vs 4x2)"),
      std::string::npos);
}

TEST(Compare, NanFailsThePixelWhateverTheThresholds) {
  ImageRGBA a = constant(2, 2, 0.5f), b = a;
  b.at(1, 0)[0] = std::numeric_limits<float>::quiet_NaN();
  CompareThresholds lenient = thresholds(10, 100, 10, 100);
  CompareResult r = compareImages(a, b, lenient);
  EXPECT_EQ(r.failedPixels, 1u);
  EXPECT_TRUE(std::isinf(r.maxError));
  EXPECT_EQ(r.maxX, 1);
  EXPECT_EQ(r.maxY, 0);
  EXPECT_EQ(r.maxChannel, 0);
  EXPECT_EQ(r.meanError, 0.0);  // the finite channels agree
  // 25 % of pixels is within failpercent 100, but maxError inf > any finite hardfail.
  lenient.hardFail = 1e30;
  EXPECT_EQ(compareImages(a, b, lenient).outcome, CompareOutcome::Fail);
  // NaN in both images still fails (a NaN in a render is a bug), in either argument order.
  EXPECT_EQ(compareImages(b, b, {}).outcome, CompareOutcome::Fail);
  EXPECT_EQ(compareImages(b, a, {}).outcome, CompareOutcome::Fail);
}

TEST(Compare, InfinityFailsEvenWhenBothImagesHoldIt) {
  // The same +Inf or -Inf in both images is no agreement: inf - inf is NaN, and a render that
  // holds Inf is broken however often it is rendered. Every such pixel is counted.
  for (const float inf :
       {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity()}) {
    ImageRGBA a = constant(2, 2, 0.5f), c = a;
    c.at(0, 0)[1] = inf;
    c.at(1, 1)[3] = inf;  // alpha is a channel like the others
    const CompareResult same = compareImages(c, c, thresholds(10, 100, 10, 100));
    EXPECT_EQ(same.outcome, CompareOutcome::Fail) << same.message;
    EXPECT_EQ(same.nonFinitePixels, 2u);
    EXPECT_TRUE(std::isinf(same.maxError));
    EXPECT_NE(same.message.find("2 pixels with NaN/Inf"), std::string::npos) << same.message;
    EXPECT_EQ(compareImages(a, c, {}).nonFinitePixels, 2u);
    EXPECT_EQ(compareImages(c, a, {}).nonFinitePixels, 2u);
    EXPECT_TRUE(std::isinf(differenceImage(c, c).at(0, 0)[1]));
  }
}

TEST(Compare, AddedNonFinitePixelsFailAComparisonThatPassed) {
  const ImageRGBA a = constant(2, 2, 0.5f);
  CompareResult r = compareImages(a, a, {});
  ASSERT_EQ(r.outcome, CompareOutcome::Pass);
  addNonFinitePixels(r, 0, {});
  EXPECT_EQ(r.outcome, CompareOutcome::Pass);
  addNonFinitePixels(r, 3, {});
  EXPECT_EQ(r.outcome, CompareOutcome::Fail);
  EXPECT_EQ(r.nonFinitePixels, 3u);
  EXPECT_EQ(r.message.rfind("FAILURE", 0), 0u) << r.message;
  EXPECT_NE(r.message.find("3 pixels with NaN/Inf"), std::string::npos) << r.message;
}

TEST(Compare, DifferenceImageIsAbsolutePerChannel) {
  ImageRGBA a = constant(2, 1, 0.5f), b = a;
  b.at(0, 0)[0] = 0.25f;
  b.at(1, 0)[3] = 0.75f;
  b.at(1, 0)[2] = std::numeric_limits<float>::quiet_NaN();
  ImageRGBA d = differenceImage(a, b);
  ASSERT_EQ(d.width, 2);
  ASSERT_EQ(d.height, 1);
  EXPECT_EQ(d.at(0, 0)[0], 0.25f);
  EXPECT_EQ(d.at(0, 0)[1], 0.0f);
  EXPECT_EQ(d.at(1, 0)[3], 0.25f);
  EXPECT_TRUE(std::isinf(d.at(1, 0)[2]));
  EXPECT_EQ(differenceImage(b, a).at(0, 0)[0], 0.25f);
}

TEST(Compare, RelativeThresholdNeedsBothCriteria) {
  // idiff: a value fails when |a-b| > fail AND |a-b| / mean(|a|, |b|) > failrelative.
  ImageRGBA a = constant(2, 1, 0.5f), b = a;
  b.at(0, 0)[0] = 10.0f, a.at(0, 0)[0] = 9.5f;  // 0.5 off, 5.1 % of the mean
  b.at(1, 0)[1] = 0.6f;                         // 0.1 off, 18 % of the mean
  CompareThresholds t = thresholds(0.05, 0, 1, 100);
  EXPECT_EQ(compareImages(a, b, t).failedPixels, 2u);
  t.failRelative = 0.1;
  CompareResult r = compareImages(a, b, t);
  EXPECT_EQ(r.failedPixels, 1u);  // only the 18 % one
  t.failRelative = 0.2;
  EXPECT_EQ(compareImages(a, b, t).failedPixels, 0u);
  EXPECT_EQ(compareImages(a, b, t).outcome, CompareOutcome::Pass);
  t.warn = 0.05, t.warnPercent = 0, t.warnRelative = 0.1;
  r = compareImages(a, b, t);
  EXPECT_EQ(r.warnedPixels, 1u);
  EXPECT_EQ(r.outcome, CompareOutcome::Warn);
}

TEST(Compare, AllowFailuresPassesOutright) {
  ImageRGBA a = constant(4, 4, 0.5f), b = a;
  b.at(1, 1)[0] = 0.9f;
  CompareThresholds t = thresholds(1e-6, 0);
  t.hardFail = 0.1;
  EXPECT_EQ(compareImages(a, b, t).outcome, CompareOutcome::Fail);
  t.allowFailures = 1;  // by any amount: the hardfail too (as idiff)
  EXPECT_EQ(compareImages(a, b, t).outcome, CompareOutcome::Pass);
  b.at(2, 2)[1] = 0.6f;
  EXPECT_EQ(compareImages(a, b, t).outcome, CompareOutcome::Fail);
  // A NaN is never allowed.
  ImageRGBA n = a;
  n.at(0, 0)[2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(compareImages(a, n, t).outcome, CompareOutcome::Fail);
}

TEST(Compare, EveryChannelOfEveryLayer) {
  ChannelImage a = channelImageFromRgba(constant(2, 2, 0.5f));
  a.addChannel("albedo.R", std::vector<float>(4, 0.25f));
  a.addChannel("Z", std::vector<float>(4, 3.0f));
  ChannelImage b = a;
  b.planes[5][2] = 3.5f;  // Z of pixel (0, 1)
  CompareResult r = compareImages(a, b, {});
  EXPECT_EQ(r.outcome, CompareOutcome::Fail);
  EXPECT_EQ(r.maxChannelName, "Z");
  EXPECT_EQ(r.maxX, 0);
  EXPECT_EQ(r.maxY, 1);
  ASSERT_EQ(r.maxPixelTest.size(), 6u);
  EXPECT_EQ(r.maxPixelTest[5], 3.5f);
  EXPECT_EQ(r.perChannel[5].maxError, 0.5);
  EXPECT_EQ(r.perChannel[4].maxError, 0.0);
  // The same channels in another order still match by name.
  ChannelImage reordered;
  reordered.width = reordered.height = 2;
  for (int c = a.channels() - 1; c >= 0; --c) reordered.addChannel(a.names[c], a.planes[c]);
  EXPECT_EQ(compareImages(a, reordered, {}).outcome, CompareOutcome::Pass);
  // A channel only one side has: not comparable (idiff: channel counts differ).
  ChannelImage fewer = a;
  fewer.names.pop_back(), fewer.planes.pop_back();
  r = compareImages(a, fewer, {});
  EXPECT_EQ(r.outcome, CompareOutcome::NotComparable);
  EXPECT_NE(r.message.find("only the reference has Z (--channels R,G,B,A,albedo.R compares "
                           "the ones both have)"),
            std::string::npos)
      << r.message;
  // Alpha is one of them: no A is invented for the image without it.
  ChannelImage noAlpha = channelImageFromRgba(constant(2, 2, 0.5f), false);
  r = compareImages(channelImageFromRgba(constant(2, 2, 0.5f)), noAlpha, {});
  EXPECT_EQ(r.outcome, CompareOutcome::NotComparable);
  EXPECT_NE(r.message.find("only the reference has A (--channels R,G,B compares"),
            std::string::npos)
      << r.message;
  // --channels narrows.
  ChannelImage na, nb;
  ASSERT_EQ(selectChannels(a, splitChannelList("R, G,B"), na), "");
  ASSERT_EQ(selectChannels(b, splitChannelList("R,G,B"), nb), "");
  EXPECT_EQ(compareImages(na, nb, {}).outcome, CompareOutcome::Pass);
  EXPECT_EQ(selectChannels(a, {"R", "N.X"}, na), "N.X");
  EXPECT_EQ(channelLayer("albedo.R"), "albedo");
  EXPECT_EQ(channelLayer("Z"), "");
}

TEST(Compare, SignedAndScaledDifference) {
  ChannelImage a = channelImageFromRgba(constant(2, 1, 0.5f));
  ChannelImage b = a;
  b.planes[0][0] = 0.75f;
  ChannelImage d = differenceImage(a, b, false, 2.0);
  ASSERT_EQ(d.channels(), 4);
  EXPECT_FLOAT_EQ(d.planes[0][0], -0.5f);  // (reference - test) * scale, as idiff -o
  EXPECT_FLOAT_EQ(differenceImage(a, b, true, 2.0).planes[0][0], 0.5f);
  EXPECT_FLOAT_EQ(d.planes[1][0], 0.0f);
}

}  // namespace
}  // namespace illum
