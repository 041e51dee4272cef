// The guide table of Distribution1D (lights/distribution.h) only shortens the search: every
// lookup must return the bin a search of the whole cumulative table returns.
#include "lights/distribution.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace illum {
namespace {

// The reference: first bin whose upper cdf exceeds u over the whole table, never an empty bin.
size_t wholeTableBin(const Distribution1D& d, float u) {
  const std::vector<float>& cdf = d.cdf();
  size_t i = size_t(std::upper_bound(cdf.begin() + 1, cdf.end(), u) - cdf.begin()) - 1;
  i = std::min(i, d.size() - 1);
  while (i > 0 && d.weights()[i] == 0) --i;
  return i;
}

void expectSameBins(const std::vector<float>& weights, std::mt19937& rng) {
  const Distribution1D d(weights);
  std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
  std::vector<float> us;
  for (int k = 0; k < 20000; ++k) us.push_back(uniform(rng));
  // The cdf values themselves, their neighbours and the bucket edges k / n: where a guide
  // entry and a bin boundary can disagree by one rounding.
  for (size_t i = 0; i < d.cdf().size(); ++i) {
    const float c = d.cdf()[i];
    for (float v : {c, std::nextafter(c, 0.0f), std::nextafter(c, 2.0f)}) us.push_back(v);
  }
  for (size_t k = 0; k <= d.size(); ++k) {
    const float e = float(k) / float(d.size());
    for (float v : {e, std::nextafter(e, 0.0f), std::nextafter(e, 2.0f)}) us.push_back(v);
  }
  us.push_back(0x1.fffffep-1f);
  for (float u : us) {
    if (!(u >= 0 && u < 1)) continue;
    float pmf = 0, remapped = 0;
    ASSERT_EQ(d.sampleDiscrete(u, &pmf, &remapped), wholeTableBin(d, u))
        << "u " << u << " of " << weights.size() << " bins";
  }
}

TEST(Distribution1D, GuideTableReturnsTheWholeTableSearchsBin) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
  for (int n : {9, 16, 100, 512, 4096}) {
    std::vector<float> smooth(static_cast<size_t>(n)), spiky(static_cast<size_t>(n)),
        gappy(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      smooth[size_t(i)] = 1 + std::sin(float(i));
      spiky[size_t(i)] = uniform(rng) < 0.02f ? 1000 * uniform(rng) : 1e-3f * uniform(rng);
      gappy[size_t(i)] = (i / 7) % 3 == 0 ? uniform(rng) : 0;  // runs of empty bins
    }
    gappy[size_t(n - 1)] = 0;  // the last bins empty: u near 1 falls back to a filled one
    expectSameBins(smooth, rng);
    expectSameBins(spiky, rng);
    expectSameBins(gappy, rng);
  }
  // One heavy bin among thousands of tiny ones: most guide buckets point at it.
  std::vector<float> one(3000, 1e-6f);
  one[1234] = 1e6f;
  expectSameBins(one, rng);
}

TEST(Distribution1D, GuidedContinuousSamplesKeepTheirDensity) {
  // A histogram of sampleContinuous over a stepped density matches the density.
  std::vector<float> w(64);
  for (size_t i = 0; i < w.size(); ++i) w[i] = float(1 + i % 4);
  const Distribution1D d(w);
  std::vector<int> counts(w.size(), 0);
  const int n = 256000;
  for (int k = 0; k < n; ++k) {
    float pdf = 0;
    const float x = d.sampleContinuous((float(k) + 0.5f) / float(n), &pdf);
    ++counts[std::min(size_t(x * float(w.size())), w.size() - 1)];
  }
  double total = 0;
  for (float v : w) total += v;
  for (size_t i = 0; i < w.size(); ++i)
    EXPECT_NEAR(double(counts[i]) / n, double(w[i]) / total, 1e-4) << "bin " << i;
}

}  // namespace
}  // namespace illum
