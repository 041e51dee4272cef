// Piecewise-constant distributions for importance sampling (lights by power, environment maps).
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "core/math.h"

namespace illum {

class Distribution1D {
 public:
  Distribution1D() = default;
  explicit Distribution1D(const std::vector<float>& weights) { build(weights); }

  void build(const std::vector<float>& weights) {
    const size_t n = weights.size();
    func_.assign(weights.begin(), weights.end());
    cdf_.assign(n + 1, 0.0f);
    double acc = 0;
    for (size_t i = 0; i < n; ++i) {
      double w = std::isfinite(weights[i]) ? std::max(0.0f, weights[i]) : 0.0;
      func_[i] = float(w);
      acc += w;
      cdf_[i + 1] = float(acc);
    }
    total_ = float(acc);
    if (acc <= 0) {  // all zero: fall back to uniform
      for (size_t i = 0; i < n; ++i) {
        func_[i] = 1;
        cdf_[i + 1] = float(i + 1) / float(n);
      }
      total_ = float(n);
    } else {
      for (size_t i = 1; i <= n; ++i) cdf_[i] = float(double(cdf_[i]) / acc);
    }
    if (n) cdf_[n] = 1.0f;
  }

  size_t size() const { return func_.size(); }
  // The normalised cumulative table (size() + 1 entries, 0 ... 1) and the weights, for batched
  // samplers that search it themselves.
  const std::vector<float>& cdf() const { return cdf_; }
  const std::vector<float>& weights() const { return func_; }
  float total() const { return total_; }
  float probability(size_t i) const { return total_ > 0 ? func_[i] / total_ : 0; }

  // Discrete choice; *remapped receives u rescaled to [0,1) within the chosen bin.
  size_t sampleDiscrete(float u, float* pmf = nullptr, float* remapped = nullptr) const {
    size_t i = findBin(u);
    if (pmf) *pmf = probability(i);
    if (remapped) {
      float width = cdf_[i + 1] - cdf_[i];
      *remapped = width > 0 ? std::min((u - cdf_[i]) / width, 0x1.fffffep-1f) : 0.0f;
    }
    return i;
  }

  // Continuous sample in [0,1) with density pdf (w.r.t. [0,1)).
  float sampleContinuous(float u, float* pdf, size_t* bin = nullptr) const {
    size_t i = findBin(u);
    float width = cdf_[i + 1] - cdf_[i];
    float du = width > 0 ? (u - cdf_[i]) / width : 0.0f;
    if (pdf) *pdf = total_ > 0 ? func_[i] * float(size()) / total_ : 0;
    if (bin) *bin = i;
    return std::min((float(i) + du) / float(size()), 0x1.fffffep-1f);
  }
  float pdfContinuous(float x) const {
    size_t i = std::min(size_t(std::max(x, 0.0f) * float(size())), size() - 1);
    return total_ > 0 ? func_[i] * float(size()) / total_ : 0;
  }

 private:
  size_t findBin(float u) const {
    // First index with cdf[i+1] > u.
    auto it = std::upper_bound(cdf_.begin() + 1, cdf_.end(), u);
    size_t i = size_t(it - cdf_.begin()) - 1;
    i = std::min(i, func_.size() - 1);
    // Rounding can leave u just above the last non-empty bin's cdf: never return an empty bin.
    while (i > 0 && func_[i] == 0) --i;
    return i;
  }

  std::vector<float> func_;
  std::vector<float> cdf_;
  float total_ = 0;
};

class Distribution2D {
 public:
  Distribution2D() = default;
  // weights: rows (v) of `width` entries each.
  Distribution2D(const std::vector<float>& weights, int width, int height) {
    rows_.resize(size_t(height));
    std::vector<float> marginal(static_cast<size_t>(height));
    for (int y = 0; y < height; ++y) {
      std::vector<float> row(weights.begin() + std::ptrdiff_t(y) * width,
                             weights.begin() + std::ptrdiff_t(y + 1) * width);
      rows_[size_t(y)].build(row);
      double sum = 0;
      for (float w : row) sum += std::max(0.0f, w);
      marginal[size_t(y)] = float(sum);
    }
    marginal_.build(marginal);
  }
  bool empty() const { return rows_.empty(); }

  Vec2f sample(Vec2f u, float* pdf) const {
    float pdfV = 0, pdfU = 0;
    size_t row = 0;
    float v = marginal_.sampleContinuous(u.y, &pdfV, &row);
    float uu = rows_[row].sampleContinuous(u.x, &pdfU);
    *pdf = pdfV * pdfU;
    return {uu, v};
  }
  float pdf(Vec2f uv) const {
    size_t row = std::min(size_t(std::max(uv.y, 0.0f) * float(rows_.size())), rows_.size() - 1);
    return marginal_.pdfContinuous(uv.y) * rows_[row].pdfContinuous(uv.x);
  }

 private:
  std::vector<Distribution1D> rows_;
  Distribution1D marginal_;
};

}  // namespace illum
