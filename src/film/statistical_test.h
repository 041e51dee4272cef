// A statistical comparison of two Monte Carlo renders that tolerates noise without hiding real
// changes (issue #9; Mitsuba's render tests use the per-pixel part, ux-conventions.md §2).
//
// Each tested channel c of each pixel i gives Welch's statistic
//   t = (test - refMean) / sqrt(refVar + testVar)
// where the variances are those of the pixel means (the renderer's `variance` AOV), with
// Welch-Satterthwaite degrees of freedom from the sample counts (a standard normal when the
// counts are unknown). A per-pixel test alone cannot see a small change under large noise (a 3%
// shift of one material under 10% pixel noise), so the same statistic is also formed for block
// means at scales 2, 4, 8, ... pixels up to the whole image (block difference over the square
// root of the summed variances). Every test of every scale and channel shares one family-wise
// significance alpha through Šidák's correction over their total number.
// Verdict: Fail when more than `allowedFailFraction` of the pixels fail, or when any block at
// any scale fails (more than that fraction of the blocks, rounded down). Pixels that fail within
// the allowance (fireflies) are left out of the block means.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "film/channel_image.h"
#include "film/compare.h"

namespace illum {

// A reference mean with the variance of each pixel's mean.
struct StatisticalReference {
  int width = 0, height = 0;
  std::vector<std::string> channels;         // tested channels (R, G, B: those with a variance)
  std::vector<std::vector<float>> mean;      // per channel
  std::vector<std::vector<float>> variance;  // variance of the reference mean, per channel
  // Variance of the mean of one render made like the reference, per channel, and its sample
  // count: what a test without its own variance is assumed to have (scaled by the sample
  // counts when both are known).
  std::vector<std::vector<float>> singleRenderVariance;
  int singleRenderSpp = 0;
  // Degrees of freedom of the variance estimates (0 = treat as exact, i.e. normal statistics).
  double varianceDof = 0;
  // Made from a pair without variance layers: the radius of the window their difference was
  // averaged over; -1 otherwise. A test made as they were (same spp, no variance layer of its
  // own) then joins the estimate (statisticalCompare).
  int pairWindowRadius = -1;
  std::string source;  // how it was made, for the report
};

// The variance layer of a render (`illum render --aov variance`): channel X is tested when the
// image has variance.X. Returns "" or why not.
std::string statisticalReferenceFromVariance(const ChannelImage& reference,
                                             StatisticalReference& out);

// Two renders of the same scene and spp with different seeds. Their mean is the reference; the
// variance of one render's pixel mean is estimated from the pair as the local average of
// (a - b)^2 / 2 over a (2r+1)^2 window (`windowRadius`), one degree of freedom per pixel of the
// window, since two values alone give a single, very noisy degree of freedom. (Variance layers of
// the two files, when present, are used instead: their mean over 4 is the mean's variance.)
// Under the hypothesis tested a third render (the test, at the same spp) is drawn as the two
// are, so statisticalCompare pools it in: the windowed sample variance of the three values,
// 0.5 (a - b)^2/2 + (x - m)^2/3 per pixel, two degrees of freedom per pixel. The pair alone
// often says 0 where a rare bright path (a light seen through a gap) was drawn by neither, and
// unchanged scenes failed: 5 of 10 at 16 spp.
std::string statisticalReferenceFromPair(const ChannelImage& a, const ChannelImage& b,
                                         StatisticalReference& out, int windowRadius = 2);

struct StatisticalOptions {
  double alpha = 0.01;  // family-wise significance
  // Of the pixels (and of the blocks of each scale); Mitsuba needs 99.75 % of pixels to pass.
  double allowedFailFraction = 0.0025;
};

struct StatisticalScale {
  int blockSize = 1;  // 1: the per-pixel test
  size_t tests = 0;   // blocks times channels
  size_t blocks = 0, failedBlocks = 0, allowedBlocks = 0;
  double smallestP = 1;
  int worstX = 0, worstY = 0;  // top-left pixel of the block with the smallest p
  std::string worstChannel;
  double worstDifference = 0;  // mean test - reference there, relative to the reference mean
};

struct StatisticalResult {
  CompareOutcome outcome = CompareOutcome::Pass;
  int width = 0, height = 0;
  std::vector<std::string> channels;
  std::string testVariance;  // where the test's variance came from
  size_t tests = 0;
  double alpha = 0, perTestAlpha = 0, allowedFailFraction = 0;
  std::vector<StatisticalScale> scales;  // scales[0] is per pixel
  size_t failedPixels = 0, allowedPixels = 0;
  std::array<size_t, 10> pValueHistogram{};  // per-pixel, per-channel p-values in tenths
  // Per pixel: 0 passed, 1 inside a failing block, 2 failed the per-pixel test.
  std::vector<uint8_t> failureMap;
  double medianRelativeNoise = 0;  // median over pixels of sqrt(refVar + testVar) / |refMean|
  std::string message;
};

StatisticalResult statisticalCompare(const StatisticalReference& reference,
                                     const ChannelImage& test, const StatisticalOptions& options);

// The failing pixels over a dimmed grey reference: red pixels failed the per-pixel test, orange
// ones lie in a failing block (display-referred values in [0, 1]).
ImageRGBA statisticalFailureImage(const StatisticalResult& result,
                                  const StatisticalReference& reference);

}  // namespace illum
