#include "lights/distribution.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/hash.h"

namespace illum {
namespace {

// Distribution2D as a marginal and one Distribution1D per row: what the flat, guided layout
// must reproduce bit for bit (lights/distribution.h).
struct RowsReference {
  std::vector<Distribution1D> rows;
  Distribution1D marginal;
  RowsReference(const std::vector<float>& w, int width, int height) {
    std::vector<float> m(static_cast<size_t>(height));
    for (int y = 0; y < height; ++y) {
      std::vector<float> row(w.begin() + y * width, w.begin() + (y + 1) * width);
      rows.emplace_back(row);
      double sum = 0;
      for (float v : row) sum += std::max(0.0f, v);
      m[size_t(y)] = float(sum);
    }
    marginal.build(m);
  }
  Vec2f sample(Vec2f u, float* pdf) const {
    float pdfV = 0, pdfU = 0;
    size_t row = 0;
    const float v = marginal.sampleContinuous(u.y, &pdfV, &row);
    const float x = rows[row].sampleContinuous(u.x, &pdfU);
    *pdf = pdfV * pdfU;
    return {x, v};
  }
  float pdf(Vec2f uv) const {
    const size_t row = std::min(size_t(std::max(uv.y, 0.0f) * float(rows.size())), rows.size() - 1);
    return marginal.pdfContinuous(uv.y) * rows[row].pdfContinuous(uv.x);
  }
};

float unit(uint32_t a, uint32_t b) { return float(hashValues(a, b) >> 8) * 0x1p-24f; }

TEST(Distribution2D, GuidedSamplesAndPdfsAreThoseOfPerRowDistributions) {
  const int sizes[][2] = {{1, 1}, {1, 5}, {15, 3}, {16, 4}, {17, 2}, {33, 7}, {64, 32}, {512, 16}};
  for (const auto& size : sizes) {
    const int w = size[0], h = size[1];
    std::vector<float> weights(size_t(w) * size_t(h));
    for (size_t i = 0; i < weights.size(); ++i) {
      const uint32_t r = hashValues(uint32_t(i), uint32_t(w), uint32_t(h));
      // Empty bins, runs of empty bins, a whole empty row, and a wide range of values.
      const bool empty = r % 7 == 0 || (i / size_t(w)) % 5 == 3 || (i % size_t(w)) % 16 < 3;
      weights[i] = empty ? 0.0f : std::ldexp(float(r % 1000 + 1), int(r % 9) - 4);
    }
    // Most of a row's mass in one bin (every other row): guide intervals inside one bin.
    for (int y = 0; y < h; y += 2) weights[size_t(y) * size_t(w) + size_t(3 * y % w)] = 1e6f;
    const Distribution2D d(weights, w, h);
    const RowsReference ref(weights, w, h);
    std::vector<Vec2f> us;
    for (uint32_t k = 0; k < 4000; ++k) us.push_back({unit(k, 1), unit(k, 2)});
    // Exact cdf values and their neighbours in every row: ties at block and bin edges.
    for (size_t y = 0; y < ref.rows.size(); ++y)
      for (float c : ref.rows[y].cdf())
        for (float x : {c, std::nextafter(c, 0.0f), std::nextafter(c, 1.0f)})
          us.push_back({std::min(x, 0x1.fffffep-1f), (float(y) + 0.5f) / float(h)});
    // The edges j / g of guide tables of a few densities, and their neighbours.
    for (int g : {w, (w + 3) / 4, (w + 7) / 8, (w + 15) / 16})
      for (int j = 0; j < g; ++j)
        for (int y : {0, h / 2, h - 1}) {
          const float c = float(j) / float(g);
          for (float x : {c, std::nextafter(c, 0.0f), std::nextafter(c, 1.0f)})
            us.push_back({std::clamp(x, 0.0f, 0x1.fffffep-1f), (float(y) + 0.5f) / float(h)});
        }
    for (const Vec2f& u : us) {
      float pa = -1, pb = -2;
      const Vec2f a = d.sample(u, &pa), b = ref.sample(u, &pb);
      ASSERT_EQ(a.x, b.x) << w << "x" << h << " u " << u.x << ", " << u.y;
      ASSERT_EQ(a.y, b.y) << w << "x" << h;
      ASSERT_EQ(pa, pb) << w << "x" << h;
      ASSERT_EQ(d.pdf(a), ref.pdf(a)) << w << "x" << h;
      ASSERT_EQ(d.pdf(u), ref.pdf(u)) << w << "x" << h;
    }
  }
}

}  // namespace
}  // namespace illum

namespace illum {
namespace {

// The bin a plain search of the whole table finds (Distribution1D::findBin before its guide
// table): the first i with cdf[i + 1] > u, at most n - 1, then down past empty bins.
size_t wholeTableBin(const Distribution1D& d, float u) {
  const std::vector<float>& cdf = d.cdf();
  size_t i = size_t(std::upper_bound(cdf.begin() + 1, cdf.end(), u) - cdf.begin()) - 1;
  i = std::min(i, d.size() - 1);
  while (i > 0 && d.weights()[i] == 0) --i;
  return i;
}

// The guide table only narrows the search: the same bin for every u, including each cdf value
// itself and its float neighbours, for tables with runs of empty bins, one huge weight, a
// single bin and many bins.
TEST(Distribution1D, GuidedSearchFindsTheBinOfTheWholeTableSearch) {
  std::vector<std::vector<float>> tables;
  for (size_t n : {1u, 2u, 7u, 256u, 5000u}) {
    std::vector<float> w(n);
    for (size_t i = 0; i < n; ++i)
      w[i] = (i % 5 == 3 || i % 17 < 4) ? 0.0f : unit(uint32_t(n), uint32_t(i));
    if (n > 2) w[n / 3] = 1e6f;  // most of the mass in one bin
    tables.push_back(w);
  }
  tables.push_back({0, 0, 1, 0, 0});
  tables.push_back({0, 0, 0});  // all empty: uniform
  size_t checked = 0;
  for (const std::vector<float>& w : tables) {
    const Distribution1D d(w);
    Distribution1D unguided;  // the table alone, as Distribution2D builds its rows
    unguided.build(w, false);
    std::vector<float> us;
    for (uint32_t k = 0; k < 20000; ++k) us.push_back(unit(7, k));
    for (float c : d.cdf())
      for (float u : {c, std::nextafter(c, 0.0f), std::nextafter(c, 1.0f)})
        if (u >= 0 && u < 1) us.push_back(u);
    us.push_back(0.0f);
    us.push_back(0x1.fffffep-1f);
    for (float u : us) {
      float pmf = 0;
      ASSERT_EQ(d.sampleDiscrete(u, &pmf), wholeTableBin(d, u)) << w.size() << " bins, u " << u;
      ASSERT_EQ(unguided.sampleDiscrete(u, &pmf), wholeTableBin(d, u)) << w.size() << " bins";
      ++checked;
    }
  }
  EXPECT_GT(checked, 100000u);
}

}  // namespace
}  // namespace illum
