// Piecewise-constant distributions for importance sampling (lights by power, environment maps).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/math.h"

namespace illum {

class Distribution1D {
 public:
  Distribution1D() = default;
  explicit Distribution1D(const std::vector<float>& weights) { build(weights); }

  // withGuide false: the table only (Distribution2D copies its rows' tables and searches them
  // its own way).
  void build(const std::vector<float>& weights, bool withGuide = true) {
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
    if (withGuide)
      buildGuide();
    else
      guide_.clear();  // findBin then searches the whole table
  }

  size_t size() const { return func_.size(); }
  // The normalised cumulative table (size() + 1 entries, 0 ... 1) and the weights, for batched
  // samplers that search it themselves.
  const std::vector<float>& cdf() const { return cdf_; }
  const std::vector<float>& weights() const { return func_; }
  // The guide table (empty: none), for batched samplers (lights/environment_lanes.h).
  const std::vector<uint32_t>& guide() const { return guide_; }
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
  // The guide's threshold j: j / g in float, computed the same way when building and searching.
  float guideThreshold(size_t j) const { return float(j) / float(guide_.size() - 1); }

  // guide_[j] (j = 0 ... g): the first index i with cdf[i + 1] > j / g, so that the bin of any
  // u in [j / g, (j + 1) / g) lies in [guide_[j], guide_[j + 1]]: the search then looks at a
  // bin or two instead of the whole table (Chen and Asau's guide table).
  void buildGuide() {
    const size_t n = func_.size();
    const size_t g = std::max<size_t>(1, n);
    guide_.assign(g + 1, 0);
    size_t i = 0;
    for (size_t j = 0; j <= g; ++j) {
      const float threshold = float(j) / float(g);
      while (i < n && !(cdf_[i + 1] > threshold)) ++i;
      guide_[j] = uint32_t(i);
    }
  }

  size_t findBin(float u) const {
    // First index with cdf[i+1] > u, searched between the guide's bounds (in the whole table
    // where rounding put u outside its guide interval).
    size_t lo = 0, hi = func_.size();
    if (guide_.size() > 1) {
      const size_t g = guide_.size() - 1;
      const size_t j = std::min(size_t(std::max(u, 0.0f) * float(g)), g - 1);
      if (!(u < guideThreshold(j)) && u < guideThreshold(j + 1)) lo = guide_[j], hi = guide_[j + 1];
    }
    auto it = std::upper_bound(cdf_.begin() + 1 + std::ptrdiff_t(lo),
                               cdf_.begin() + 1 + std::ptrdiff_t(hi), u);
    size_t i = size_t(it - cdf_.begin()) - 1;
    i = std::min(i, func_.size() - 1);
    // Rounding can leave u just above the last non-empty bin's cdf: never return an empty bin.
    while (i > 0 && func_[i] == 0) --i;
    return i;
  }

  std::vector<float> func_;
  std::vector<float> cdf_;
  std::vector<uint32_t> guide_;  // empty: none (search the whole table)
  float total_ = 0;
};

// A 2-D piecewise-constant distribution over rows (v) of `width` bins, sampled by inverting the
// marginal over rows, then the chosen row (so that stratified u stay stratified).
//
// Laid out for the cache, as an environment map's table is sampled at random rows on every
// light sample: each row's bins hold their upper cdf and weight side by side (the bin a search
// ends on is then read from the line the search last touched), and each row has a guide table
// (Chen and Asau's, as Distribution1D's) of one entry per kGuideBins bins, which narrows the
// search to the few bins between two entries: a sample reads one guide entry and one or two
// lines of bins. The values and the arithmetic are Distribution1D's, row by row: the same
// samples and pdfs.
class Distribution2D {
 public:
  Distribution2D() = default;
  // weights: rows (v) of `width` entries each.
  Distribution2D(const std::vector<float>& weights, int width, int height) {
    width_ = size_t(std::max(width, 0));
    height_ = size_t(std::max(height, 0));
    guideSize_ = std::max<size_t>(1, (width_ + kGuideBins - 1) / kGuideBins);
    bins_.resize(width_ * height_);
    guide_.resize((guideSize_ + 1) * height_);
    rowTotal_.resize(height_);
    std::vector<float> marginal(height_);
    Distribution1D row;
    for (size_t y = 0; y < height_; ++y) {
      row.build(std::vector<float>(weights.begin() + std::ptrdiff_t(y * width_),
                                   weights.begin() + std::ptrdiff_t((y + 1) * width_)),
                false);
      for (size_t x = 0; x < width_; ++x)
        bins_[y * width_ + x] = {row.cdf()[x + 1], row.weights()[x]};
      // guide[j] (j = 0 ... g): the first bin i with cdf[i + 1] > j / g.
      uint32_t* guide = &guide_[y * (guideSize_ + 1)];
      for (size_t j = 0, i = 0; j <= guideSize_; ++j) {
        while (i < width_ && !(row.cdf()[i + 1] > guideThreshold(j))) ++i;
        guide[j] = uint32_t(i);
      }
      rowTotal_[y] = row.total();
      double sum = 0;
      for (size_t x = 0; x < width_; ++x) sum += std::max(0.0f, weights[y * width_ + x]);
      marginal[y] = float(sum);
    }
    marginal_.build(marginal);
  }
  bool empty() const { return height_ == 0 || width_ == 0; }

  // The tables, for lane-parallel samplers that repeat sample()'s arithmetic
  // (lights/environment_lanes.h).
  struct Tables {
    const Distribution1D* marginal;
    const float* bins;  // per bin: its row's cdf at its upper end, then its weight
    const uint32_t* guide;
    const float* rowTotal;
    size_t width, height, guideSize;
  };
  Tables tables() const {
    static_assert(sizeof(Bin) == 2 * sizeof(float));
    return {&marginal_,    bins_.empty() ? nullptr : &bins_[0].cdfNext,
            guide_.data(), rowTotal_.data(),
            width_,        height_,
            guideSize_};
  }

  Vec2f sample(Vec2f u, float* pdf) const {
    float pdfV = 0;
    size_t row = 0;
    float v = marginal_.sampleContinuous(u.y, &pdfV, &row);
    return sampleInRow(row, findBin(row, u.x), u.x, pdfV, v, pdf);
  }

  float pdf(Vec2f uv) const {
    const size_t row = std::min(size_t(std::max(uv.y, 0.0f) * float(height_)), height_ - 1);
    const size_t x = std::min(size_t(std::max(uv.x, 0.0f) * float(width_)), width_ - 1);
    const float total = rowTotal_[row];
    const float pdfU = total > 0 ? bins_[row * width_ + x].weight * float(width_) / total : 0;
    return marginal_.pdfContinuous(uv.y) * pdfU;
  }

 private:
  static constexpr size_t kGuideBins = 4;  // bins per guide entry
  struct Bin {
    float cdfNext;  // the row's cdf at the bin's upper end (cdf[i + 1])
    float weight;   // the bin's weight (func[i])
  };

  // The guide's threshold j: j / g in float, computed the same way when building and searching.
  float guideThreshold(size_t j) const { return float(j) / float(guideSize_); }

  // The bins [lo, hi) of row `row` that Distribution1D::findBin's search must look at for u:
  // its bin is the first i in [lo, hi) with cdf[i + 1] > u, or hi. The guide's interval of u
  // bounds it; the whole row where rounding put u outside its interval.
  std::pair<size_t, size_t> guideRange(size_t row, float u) const {
    const size_t g = guideSize_;
    const size_t j = std::min(size_t(std::max(u, 0.0f) * float(g)), g - 1);
    if (u < guideThreshold(j) || !(u < guideThreshold(j + 1))) return {0, width_};
    const uint32_t* guide = &guide_[row * (g + 1)];
    return {guide[j], guide[j + 1]};
  }

  // One step of a binary search on [first, first + len): past the middle value when `right`
  // (first + half + 1, len - half - 1), else its lower half. Arithmetic on a mask: compilers
  // turn a select on the comparison back into a branch, which its unpredictable outcome then
  // mispredicts half the time.
  static void searchStep(size_t& first, size_t& len, bool right) {
    const size_t half = len / 2, mask = size_t(0) - size_t(right);
    first += (half + 1) & mask;
    len = half + ((len - 2 * half - 1) & mask);  // right: len - half - 1 (modulo 2^64)
  }

  // The first index in [first, first + count) whose value(index) exceeds u, or first + count:
  // an upper bound without branches (the comparisons' outcomes are unpredictable).
  template <typename Value>
  static size_t upperBound(size_t first, size_t count, float u, Value value) {
    for (size_t len = count; len > 0;) searchStep(first, len, !(u < value(first + len / 2)));
    return first;
  }

  // Distribution1D::sampleContinuous's result on row `row` for bin i.
  Vec2f sampleInRow(size_t row, size_t i, float u, float pdfV, float v, float* pdf) const {
    const Bin* bins = &bins_[row * width_];
    const float lower = i > 0 ? bins[i - 1].cdfNext : 0.0f, width = bins[i].cdfNext - lower;
    const float du = width > 0 ? (u - lower) / width : 0.0f;
    const float total = rowTotal_[row];
    const float pdfU = total > 0 ? bins[i].weight * float(width_) / total : 0;
    *pdf = pdfV * pdfU;
    return {std::min((float(i) + du) / float(width_), 0x1.fffffep-1f), v};
  }

  // The search's index i (width_ when u is past every block) as a bin: at most n - 1, then down
  // past empty bins (rounding can leave u just above the last non-empty bin's cdf).
  size_t lastFilledBin(size_t row, size_t i) const {
    const Bin* bins = &bins_[row * width_];
    i = std::min(i, width_ - 1);
    while (i > 0 && bins[i].weight == 0) --i;
    return i;
  }

  // Distribution1D::findBin on row `row`.
  size_t findBin(size_t row, float u) const {
    const Bin* bins = &bins_[row * width_];
    const auto [lo, hi] = guideRange(row, u);
    return lastFilledBin(row,
                         upperBound(lo, hi - lo, u, [&](size_t k) { return bins[k].cdfNext; }));
  }

  size_t width_ = 0, height_ = 0, guideSize_ = 1;
  std::vector<Bin> bins_;        // height rows of width bins
  std::vector<uint32_t> guide_;  // height rows of guideSize + 1 bins
  std::vector<float> rowTotal_;  // each row's Distribution1D::total()
  Distribution1D marginal_;
};

}  // namespace illum
