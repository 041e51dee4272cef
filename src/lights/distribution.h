// Piecewise-constant distributions for importance sampling (lights by power, environment maps).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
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
// ends on is then read from the line the search last touched), and a guide of every 16th cdf
// value of every row, small enough to stay cached, narrows the search to one block of 16 bins.
// The values and the arithmetic are Distribution1D's, row by row: the same samples and pdfs.
class Distribution2D {
 public:
  Distribution2D() = default;
  // weights: rows (v) of `width` entries each.
  Distribution2D(const std::vector<float>& weights, int width, int height) {
    width_ = size_t(std::max(width, 0));
    height_ = size_t(std::max(height, 0));
    blocks_ = (width_ + kBlock - 1) / kBlock;
    bins_.resize(width_ * height_);
    guide_.resize(blocks_ * height_);
    rowTotal_.resize(height_);
    std::vector<float> marginal(height_);
    Distribution1D row;
    for (size_t y = 0; y < height_; ++y) {
      row.build(std::vector<float>(weights.begin() + std::ptrdiff_t(y * width_),
                                   weights.begin() + std::ptrdiff_t((y + 1) * width_)),
                false);
      for (size_t x = 0; x < width_; ++x)
        bins_[y * width_ + x] = {row.cdf()[x + 1], row.weights()[x]};
      for (size_t k = 0; k < blocks_; ++k)
        guide_[y * blocks_ + k] = row.cdf()[std::min((k + 1) * kBlock, width_)];
      rowTotal_[y] = row.total();
      double sum = 0;
      for (size_t x = 0; x < width_; ++x) sum += std::max(0.0f, weights[y * width_ + x]);
      marginal[y] = float(sum);
    }
    marginal_.build(marginal);
  }
  bool empty() const { return height_ == 0 || width_ == 0; }

  Vec2f sample(Vec2f u, float* pdf) const {
    float pdfV = 0;
    size_t row = 0;
    float v = marginal_.sampleContinuous(u.y, &pdfV, &row);
    return sampleInRow(row, findBin(row, u.x), u.x, pdfV, v, pdf);
  }

  // sample() for u[0, n), interleaved: each step of the searches is taken for a chunk of
  // samples before the next step, so that their dependent loads (the row tables are cache
  // misses on large maps) overlap instead of waiting one behind the other. The same values as
  // n calls of sample().
  void sampleMany(const Vec2f* u, int n, Vec2f* uv, float* pdf) const {
    constexpr int kChunk = 16;
    for (int start = 0; start < n; start += kChunk) {
      const int m = std::min(kChunk, n - start);
      const Vec2f* uc = u + start;
      size_t row[kChunk], first[kChunk], bin[kChunk];
      float pdfV[kChunk], v[kChunk];
      for (int k = 0; k < m; ++k) {
        v[k] = marginal_.sampleContinuous(uc[k].y, &pdfV[k], &row[k]);
        first[k] = 0;
      }
      upperBoundMany(
          m, first, uc, [&](int) { return blocks_; },
          [&](int k, size_t j) { return guide_[row[k] * blocks_ + std::min(j, blocks_ - 1)]; });
      for (int k = 0; k < m; ++k) bin[k] = first[k] * kBlock;
      upperBoundMany(
          m, bin, uc,
          [&](int k) { return bin[k] < width_ ? std::min(bin[k] + kBlock, width_) - bin[k] : 0; },
          [&](int k, size_t j) {
            return bins_[row[k] * width_ + std::min(j, width_ - 1)].cdfNext;
          });
      for (int k = 0; k < m; ++k)
        uv[start + k] = sampleInRow(row[k], lastFilledBin(row[k], bin[k]), uc[k].x, pdfV[k], v[k],
                                    &pdf[start + k]);
    }
  }
  float pdf(Vec2f uv) const {
    const size_t row = std::min(size_t(std::max(uv.y, 0.0f) * float(height_)), height_ - 1);
    const size_t x = std::min(size_t(std::max(uv.x, 0.0f) * float(width_)), width_ - 1);
    const float total = rowTotal_[row];
    const float pdfU = total > 0 ? bins_[row * width_ + x].weight * float(width_) / total : 0;
    return marginal_.pdfContinuous(uv.y) * pdfU;
  }

 private:
  static constexpr size_t kBlock = 16;
  struct Bin {
    float cdfNext;  // the row's cdf at the bin's upper end (cdf[i + 1])
    float weight;   // the bin's weight (func[i])
  };

  // Distribution1D::findBin on row `row`: the number of the row's cdf[1..n] values <= u (the
  // guide's count gives whole blocks, the block after it the rest), at most n - 1, then down
  // past empty bins.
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

  // upperBound() for the lanes k < m at once, step by step: lane k searches count(k) values
  // value(k, j), j in [first[k], first[k] + count(k)), and leaves its result in first[k]. A
  // lane whose search has ended takes the remaining steps as no-ops, whose value() it ignores
  // (value() must accept one index past the lane's range); the outcomes are upperBound()'s.
  template <typename Count, typename Value>
  static void upperBoundMany(int m, size_t* first, const Vec2f* u, Count count, Value value) {
    constexpr int kMax = 16;
    size_t len[kMax], steps = 0;
    for (int k = 0; k < m; ++k) {
      len[k] = count(k);
      steps = std::max(steps, len[k]);
    }
    for (; steps > 0; steps /= 2) {  // every lane's len at least halves each step
      for (int k = 0; k < m; ++k) {
        const size_t at = first[k] + len[k] / 2;
        const float x = value(k, at);
        searchStep(first[k], len[k], (len[k] > 0) & !(u[k].x < x));
      }
    }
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

  size_t findBin(size_t row, float u) const {
    const float* guide = &guide_[row * blocks_];
    const Bin* bins = &bins_[row * width_];
    const size_t block = upperBound(0, blocks_, u, [&](size_t k) { return guide[k]; });
    size_t i = width_;
    if (block < blocks_) {
      const size_t first = block * kBlock;
      i = upperBound(first, std::min(first + kBlock, width_) - first, u,
                     [&](size_t k) { return bins[k].cdfNext; });
    }
    return lastFilledBin(row, i);
  }

  size_t width_ = 0, height_ = 0, blocks_ = 0;
  std::vector<Bin> bins_;        // height rows of width bins
  std::vector<float> guide_;     // height rows of blocks values: cdf[min(16 (k + 1), width)]
  std::vector<float> rowTotal_;  // each row's Distribution1D::total()
  Distribution1D marginal_;
};

}  // namespace illum
