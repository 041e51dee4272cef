#include "film/statistical_test.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "film/significance.h"

namespace illum {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Pixels whose samples were all equal (directly seen lights, background) have zero variance;
// their means still carry float rounding, so a difference below this relative size passes.
constexpr double kRelativeVarianceFloor = 1e-5;

std::string varianceName(const std::string& channel) { return "variance." + channel; }

// Mean of `values` over a (2r+1)^2 window clamped to the image (separable running sums).
std::vector<float> boxAverage(const std::vector<float>& values, int w, int h, int r,
                              std::vector<float>* counts) {
  std::vector<double> rows(values.size());
  std::vector<float> out(values.size());
  for (int y = 0; y < h; ++y) {
    const float* in = &values[size_t(y) * size_t(w)];
    for (int x = 0; x < w; ++x) {
      double s = 0;
      for (int k = std::max(0, x - r); k <= std::min(w - 1, x + r); ++k) s += in[k];
      rows[size_t(y) * size_t(w) + size_t(x)] = s;
    }
  }
  if (counts) counts->resize(values.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0;
      for (int k = std::max(0, y - r); k <= std::min(h - 1, y + r); ++k)
        s += rows[size_t(k) * size_t(w) + size_t(x)];
      const int n = (std::min(w - 1, x + r) - std::max(0, x - r) + 1) *
                    (std::min(h - 1, y + r) - std::max(0, y - r) + 1);
      out[size_t(y) * size_t(w) + size_t(x)] = float(s / n);
      if (counts) (*counts)[size_t(y) * size_t(w) + size_t(x)] = float(n);
    }
  return out;
}

// Sums over a block of the quantities the block statistic needs.
struct BlockSums {
  double difference = 0, reference = 0, variance = 0, dofTerm = 0;
  uint32_t pixels = 0;
  void add(const BlockSums& o) {
    difference += o.difference, reference += o.reference, variance += o.variance;
    dofTerm += o.dofTerm, pixels += o.pixels;
  }
};

// Welch's statistic of a (block) difference and its Welch-Satterthwaite degrees of freedom.
double blockPValue(const BlockSums& s) {
  if (s.pixels == 0) return 1.0;
  if (!std::isfinite(s.difference) || !std::isfinite(s.variance)) return 0.0;
  if (s.variance <= 0) return s.difference == 0 ? 1.0 : 0.0;
  const double t = s.difference / std::sqrt(s.variance);
  const double dof = s.dofTerm > 0 ? s.variance * s.variance / s.dofTerm : kInf;
  return twoSidedPValue(t, dof);
}

std::vector<int> blockSizes(int w, int h) {
  std::vector<int> sizes;
  for (int s = 2;; s *= 2) {
    sizes.push_back(s);
    if (s >= std::max(w, h)) break;
  }
  return sizes;
}

size_t blocksAt(int w, int h, int s) { return size_t((w + s - 1) / s) * size_t((h + s - 1) / s); }

}  // namespace

std::string statisticalReferenceFromVariance(const ChannelImage& reference,
                                             StatisticalReference& out) {
  StatisticalReference r;
  r.width = reference.width;
  r.height = reference.height;
  for (int c = 0; c < reference.channels(); ++c) {
    const std::string& name = reference.names[size_t(c)];
    const int v = reference.find(varianceName(name));
    if (v < 0) continue;
    r.channels.push_back(name);
    r.mean.push_back(reference.planes[size_t(c)]);
    r.variance.push_back(reference.planes[size_t(v)]);
  }
  if (r.channels.empty())
    return "the reference has no variance layer (variance.R, variance.G, variance.B: render it "
           "with --aov variance, or give a second reference render)";
  // A test without its own variance is assumed to have the reference's, smoothed over 3x3
  // pixels: one pixel's estimate from few samples is often far too small (no firefly was drawn
  // there), which a firefly in the test would then fail.
  for (const auto& v : r.variance)
    r.singleRenderVariance.push_back(boxAverage(v, r.width, r.height, 1, nullptr));
  r.singleRenderSpp = reference.samplesPerPixel;
  r.varianceDof = reference.samplesPerPixel > 1 ? reference.samplesPerPixel - 1 : 0;
  r.source =
      fmt::format("variance layer{}", reference.samplesPerPixel > 0
                                          ? fmt::format(" ({} spp)", reference.samplesPerPixel)
                                          : std::string());
  out = std::move(r);
  return {};
}

std::string statisticalReferenceFromPair(const ChannelImage& a, const ChannelImage& b,
                                         StatisticalReference& out, int windowRadius) {
  if (a.width != b.width || a.height != b.height) return "the two reference renders differ in size";
  StatisticalReference r;
  r.width = a.width;
  r.height = a.height;
  const size_t n = a.pixels();
  const bool layers = a.find("variance.R") >= 0 && b.find("variance.R") >= 0;
  for (const char* name : {"R", "G", "B"}) {
    const int ca = a.find(name), cb = b.find(name);
    if (ca < 0 || cb < 0) continue;
    std::vector<float> mean(n), variance(n), single(n);
    const float* pa = a.plane(ca);
    const float* pb = b.plane(cb);
    for (size_t i = 0; i < n; ++i) mean[i] = 0.5f * (pa[i] + pb[i]);
    if (layers) {
      const int va = a.find(varianceName(name)), vb = b.find(varianceName(name));
      if (va < 0 || vb < 0) continue;
      for (size_t i = 0; i < n; ++i) {
        single[i] = 0.5f * (a.plane(va)[i] + b.plane(vb)[i]);
        variance[i] = 0.5f * single[i];
      }
    } else {
      std::vector<float> halfSquares(n);
      for (size_t i = 0; i < n; ++i) {
        const double d = double(pa[i]) - pb[i];
        halfSquares[i] = float(0.5 * d * d);
      }
      single = boxAverage(halfSquares, a.width, a.height, windowRadius, nullptr);
      for (size_t i = 0; i < n; ++i) variance[i] = 0.5f * single[i];
      r.pairWindowRadius = windowRadius;
    }
    r.channels.push_back(name);
    r.mean.push_back(std::move(mean));
    r.variance.push_back(std::move(variance));
    r.singleRenderVariance.push_back(std::move(single));
  }
  if (r.channels.empty()) return "the two reference renders have no common R, G, B channels";
  r.singleRenderSpp = a.samplesPerPixel == b.samplesPerPixel ? a.samplesPerPixel : 0;
  const int window = (2 * windowRadius + 1) * (2 * windowRadius + 1);
  if (layers)
    r.varianceDof = a.samplesPerPixel > 1 ? 2.0 * (a.samplesPerPixel - 1) : 0;
  else
    r.varianceDof = window;  // interior pixels; border windows are smaller (slightly optimistic)
  r.source = layers ? "mean of two renders with their variance layers"
                    : fmt::format(
                          "mean of two renders, variance from their difference over {}x{} "
                          "pixels",
                          2 * windowRadius + 1, 2 * windowRadius + 1);
  out = std::move(r);
  return {};
}

StatisticalResult statisticalCompare(const StatisticalReference& ref, const ChannelImage& test,
                                     const StatisticalOptions& options) {
  StatisticalResult res;
  res.width = ref.width;
  res.height = ref.height;
  res.alpha = options.alpha;
  res.allowedFailFraction = options.allowedFailFraction;
  if (test.width != ref.width || test.height != ref.height) {
    res.outcome = CompareOutcome::NotComparable;
    res.message = fmt::format("images differ in size ({}x{} vs {}x{})", ref.width, ref.height,
                              test.width, test.height);
    return res;
  }
  const int w = ref.width, h = ref.height;
  const size_t n = size_t(w) * size_t(h);
  const int channels = int(ref.channels.size());
  const size_t channelCount = static_cast<size_t>(channels);
  std::vector<int> testIndex(channelCount), testVarianceIndex(channelCount);
  bool ownVariance = true;
  for (int c = 0; c < channels; ++c) {
    testIndex[size_t(c)] = test.find(ref.channels[size_t(c)]);
    if (testIndex[size_t(c)] < 0) {
      res.outcome = CompareOutcome::NotComparable;
      res.message = "the test has no channel " + ref.channels[size_t(c)];
      return res;
    }
    testVarianceIndex[size_t(c)] = test.find(varianceName(ref.channels[size_t(c)]));
    ownVariance = ownVariance && testVarianceIndex[size_t(c)] >= 0;
  }
  res.channels = ref.channels;
  // A test without its own variance is taken to have a single reference-like render's, scaled
  // by the sample counts; that estimate is then shared with the reference (its dof are the
  // reference's).
  const double sppRatio = ref.singleRenderSpp > 0 && test.samplesPerPixel > 0
                              ? double(ref.singleRenderSpp) / double(test.samplesPerPixel)
                              : 1.0;
  const double testDof = test.samplesPerPixel > 1 ? test.samplesPerPixel - 1 : 0;
  res.testVariance =
      ownVariance ? "the test's variance layer"
                  : fmt::format("assumed from the reference{}",
                                sppRatio != 1.0 ? fmt::format(" (x{:.4g} for the spp)", sppRatio)
                                                : std::string());

  // A pair's estimate pooled with the test (statisticalReferenceFromPair): per channel the
  // variance of one render's mean from the three values, windowed as the pair's.
  const bool pooled = !ownVariance && ref.pairWindowRadius >= 0 && sppRatio == 1.0;
  std::vector<std::vector<float>> pooledVariance;
  if (pooled) {
    res.testVariance = "pooled from the reference pair and the test";
    for (int c = 0; c < channels; ++c) {
      std::vector<float> thirdSquares(n);
      const float* x = test.plane(testIndex[size_t(c)]);
      for (size_t i = 0; i < n; ++i) {
        const double d = double(x[i]) - ref.mean[size_t(c)][i];
        thirdSquares[i] = float(d * d / 3);
      }
      std::vector<float> v = boxAverage(thirdSquares, w, h, ref.pairWindowRadius, nullptr);
      for (size_t i = 0; i < n; ++i) v[i] += 0.5f * ref.singleRenderVariance[size_t(c)][i];
      pooledVariance.push_back(std::move(v));
    }
  }

  std::vector<int> sizes = blockSizes(w, h);
  res.tests = n * size_t(channels);
  for (int s : sizes) res.tests += blocksAt(w, h, s) * size_t(channels);
  res.perTestAlpha = sidakAlpha(options.alpha, res.tests);
  res.allowedPixels = size_t(std::floor(options.allowedFailFraction * double(n)));
  res.failureMap.assign(n, 0);

  // Level 0: per pixel and channel, the difference, variance and Satterthwaite term.
  std::vector<std::vector<BlockSums>> level(channelCount, std::vector<BlockSums>(n));
  StatisticalScale pixelScale;
  pixelScale.blockSize = 1;
  pixelScale.blocks = n;
  pixelScale.tests = n * size_t(channels);
  std::vector<float> relativeNoise;
  relativeNoise.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    bool failed = false;
    double noiseSum = 0;
    int noiseCount = 0;
    for (int c = 0; c < channels; ++c) {
      const double mu = ref.mean[size_t(c)][i];
      const double x = test.plane(testIndex[size_t(c)])[i];
      double vRef = std::max(0.0f, ref.variance[size_t(c)][i]);
      double vTest, dofTerm;
      if (ownVariance) {
        // Under the hypothesis tested the test is drawn as the reference is, so its mean's
        // variance is at least the reference's per-render one scaled by the spp: a few
        // samples' own estimate is often far too small (16 samples that all missed a light
        // say 0 where the light's contribution is rare), which failed unchanged scenes in
        // dark corners (10 of 10 at 16 spp against a 256 spp reference).
        vTest = std::max({0.0, double(test.plane(testVarianceIndex[size_t(c)])[i]),
                          double(ref.singleRenderVariance[size_t(c)][i]) * sppRatio});
        dofTerm = (ref.varianceDof > 0 ? vRef * vRef / ref.varianceDof : 0.0) +
                  (testDof > 0 ? vTest * vTest / testDof : 0.0);
      } else if (pooled) {
        vTest = std::max(0.0f, pooledVariance[size_t(c)][i]);
        vRef = 0.5 * vTest;  // (the reference is the mean of two)
        const double v = vRef + vTest;
        dofTerm = ref.varianceDof > 0 ? v * v / (2 * ref.varianceDof) : 0.0;
      } else {
        vTest = std::max(0.0f, ref.singleRenderVariance[size_t(c)][i]) * sppRatio;
        const double v = vRef + vTest;
        dofTerm = ref.varianceDof > 0 ? v * v / ref.varianceDof : 0.0;
      }
      const double floorSd = kRelativeVarianceFloor * (std::fabs(mu) + std::fabs(x));
      BlockSums& s = level[size_t(c)][i];
      s.difference = x - mu;
      s.reference = mu;
      s.variance = vRef + vTest + floorSd * floorSd;
      s.dofTerm = dofTerm;
      s.pixels = 1;
      const double p = blockPValue(s);
      res.pValueHistogram[std::min<size_t>(9, size_t(std::max(0.0, p) * 10.0))]++;
      if (p < pixelScale.smallestP) {
        pixelScale.smallestP = p;
        pixelScale.worstX = int(i % size_t(w)), pixelScale.worstY = int(i / size_t(w));
        pixelScale.worstChannel = ref.channels[size_t(c)];
        pixelScale.worstDifference = mu != 0 ? (x - mu) / std::fabs(mu) : x - mu;
      }
      failed = failed || p < res.perTestAlpha;
      if (std::fabs(mu) > 1e-4) {
        noiseSum += std::sqrt(vTest) / std::fabs(mu);
        ++noiseCount;
      }
    }
    if (noiseCount) relativeNoise.push_back(float(noiseSum / noiseCount));
    if (failed) {
      ++res.failedPixels;
      res.failureMap[i] = 2;
      // Left out of the block means (a firefly must not fail every block around it).
      for (int c = 0; c < channels; ++c) level[size_t(c)][i] = BlockSums{};
    }
  }
  pixelScale.failedBlocks = res.failedPixels;
  pixelScale.allowedBlocks = res.allowedPixels;
  res.scales.push_back(pixelScale);
  if (!relativeNoise.empty()) {
    auto mid = relativeNoise.begin() + std::ptrdiff_t(relativeNoise.size() / 2);
    std::nth_element(relativeNoise.begin(), mid, relativeNoise.end());
    res.medianRelativeNoise = *mid;
  }

  // Block pyramid: each scale's sums are the sums of 2x2 blocks of the scale below.
  int lw = w, lh = h;
  bool blockFailed = false;
  for (int s : sizes) {
    const int nw = (lw + 1) / 2, nh = (lh + 1) / 2;
    StatisticalScale scale;
    scale.blockSize = s;
    scale.blocks = size_t(nw) * size_t(nh);
    scale.tests = scale.blocks * size_t(channels);
    scale.allowedBlocks = size_t(std::floor(options.allowedFailFraction * double(scale.blocks)));
    std::vector<uint8_t> failedHere(scale.blocks, 0);
    for (int c = 0; c < channels; ++c) {
      std::vector<BlockSums> next(scale.blocks);
      const std::vector<BlockSums>& cur = level[size_t(c)];
      for (int by = 0; by < nh; ++by)
        for (int bx = 0; bx < nw; ++bx) {
          BlockSums& b = next[size_t(by) * size_t(nw) + size_t(bx)];
          for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) {
              const int x = 2 * bx + dx, y = 2 * by + dy;
              if (x < lw && y < lh) b.add(cur[size_t(y) * size_t(lw) + size_t(x)]);
            }
          const double p = blockPValue(b);
          if (p < scale.smallestP) {
            scale.smallestP = p;
            scale.worstX = bx * s, scale.worstY = by * s;
            scale.worstChannel = ref.channels[size_t(c)];
            scale.worstDifference =
                b.reference != 0 ? b.difference / std::fabs(b.reference) : b.difference;
          }
          if (p < res.perTestAlpha) failedHere[size_t(by) * size_t(nw) + size_t(bx)] = 1;
        }
      level[size_t(c)] = std::move(next);
    }
    for (int by = 0; by < nh; ++by)
      for (int bx = 0; bx < nw; ++bx) {
        if (!failedHere[size_t(by) * size_t(nw) + size_t(bx)]) continue;
        ++scale.failedBlocks;
        for (int y = by * s; y < std::min(h, (by + 1) * s); ++y)
          for (int x = bx * s; x < std::min(w, (bx + 1) * s); ++x) {
            uint8_t& m = res.failureMap[size_t(y) * size_t(w) + size_t(x)];
            m = std::max<uint8_t>(m, 1);
          }
      }
    blockFailed = blockFailed || scale.failedBlocks > scale.allowedBlocks;
    res.scales.push_back(scale);
    lw = nw, lh = nh;
  }

  const bool pixelsFailed = res.failedPixels > res.allowedPixels;
  res.outcome = pixelsFailed || blockFailed ? CompareOutcome::Fail : CompareOutcome::Pass;
  std::string failedScales;
  for (const auto& sc : res.scales)
    if (sc.blockSize > 1 && sc.failedBlocks > sc.allowedBlocks)
      failedScales += fmt::format("{}{}", failedScales.empty() ? "" : ", ", sc.blockSize);
  res.message =
      fmt::format("{}: {} of {} pixels failed (allowed {}){}", outcomeName(res.outcome),
                  res.failedPixels, n, res.allowedPixels,
                  failedScales.empty() ? std::string(", no block failed")
                                       : fmt::format(", blocks of {} pixels failed", failedScales));
  return res;
}

ImageRGBA statisticalFailureImage(const StatisticalResult& result,
                                  const StatisticalReference& reference) {
  ImageRGBA img(result.width, result.height);
  const size_t n = size_t(result.width) * size_t(result.height);
  for (size_t i = 0; i < n && i < result.failureMap.size(); ++i) {
    double lum = 0;
    for (size_t c = 0; c < reference.mean.size(); ++c) lum += std::max(0.0f, reference.mean[c][i]);
    lum /= std::max<size_t>(1, reference.mean.size());
    const float grey = float(0.1 + 0.3 * lum / (1.0 + lum));
    float* p = img.at(int(i % size_t(result.width)), int(i / size_t(result.width)));
    if (result.failureMap[i] == 2)
      p[0] = 1.0f, p[1] = 0.1f, p[2] = 0.1f;
    else if (result.failureMap[i] == 1)
      p[0] = 0.5f * grey + 0.5f, p[1] = 0.5f * grey + 0.3f, p[2] = 0.5f * grey;
    else
      p[0] = p[1] = p[2] = grey;
    p[3] = 1.0f;
  }
  return img;
}

}  // namespace illum
