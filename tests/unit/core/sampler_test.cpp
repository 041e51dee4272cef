#include "core/sampler.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <vector>

namespace illum {
namespace {

TEST(Sampler, IsAPureFunctionOfItsInputs) {
  for (uint32_t dim = 0; dim < 40; ++dim) {
    EXPECT_EQ(sampleDimension(123, 7, dim), sampleDimension(123, 7, dim));
  }
  PathSampler a(pixelSeed(3, 4, 0), 5), b(pixelSeed(3, 4, 0), 5);
  a.startBounce(2);
  b.startBounce(2);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(a.next1(), b.next1());
}

TEST(Sampler, TableDrivenSobolMatchesTheBitLoop) {
  for (uint32_t i : {0u, 1u, 2u, 3u, 255u, 256u, 65535u, 123456789u, 0xffffffffu})
    for (int dim = 0; dim < 4; ++dim)
      EXPECT_EQ(sobol_detail::sobol(i, dim), sobol_detail::sobolReference(i, dim))
          << "index " << i << " dim " << dim;
}

// Dimension 1 takes the Pascal-matrix shortcut instead of the byte tables: the same points.
TEST(Sampler, SobolDimensionOneShortcutMatchesTheBitLoopAndTheTables) {
  uint32_t x = 0x9e3779b9u;
  for (int n = 0; n < 100000; ++n) {
    x = x * 1664525u + 1013904223u;
    const uint32_t index = n < 4096 ? uint32_t(n) : x;
    const uint32_t reversed = sobol_detail::reverseBits(sobol_detail::sobolReference(index, 1));
    ASSERT_EQ(sobol_detail::sobolReversedDim1(index), reversed) << index;
    const auto& t = sobol_detail::kByteTables.t[1];
    ASSERT_EQ(t[0][index & 0xffu] ^ t[1][(index >> 8) & 0xffu] ^ t[2][(index >> 16) & 0xffu] ^
                  t[3][index >> 24],
              reversed)
        << index;
  }
}

TEST(Sampler, PathSamplerEqualsSampleDimension) {
  const uint32_t seed = pixelSeed(5, 6, 1);
  PathSampler p(seed, 42);
  p.startBounce(3);
  uint32_t first = PathSampler::kCameraDims + 3 * PathSampler::kDimsPerBounce;
  for (uint32_t d = 0; d < 10; ++d) EXPECT_EQ(p.next1(), sampleDimension(seed, 42, first + d));
  p.startCamera();
  EXPECT_EQ(p.next1(), sampleDimension(seed, 42, 0));
}

TEST(Sampler, ValuesLieInUnitInterval) {
  for (uint32_t i = 0; i < 4096; ++i)
    for (uint32_t dim = 0; dim < 12; ++dim) {
      float v = sampleDimension(99, i, dim);
      EXPECT_GE(v, 0.0f);
      EXPECT_LT(v, 1.0f);
    }
}

TEST(Sampler, SeedsAndPixelsDecorrelate) {
  EXPECT_NE(pixelSeed(0, 0, 0), pixelSeed(1, 0, 0));
  EXPECT_NE(pixelSeed(0, 0, 0), pixelSeed(0, 1, 0));
  EXPECT_NE(pixelSeed(0, 0, 0), pixelSeed(0, 0, 1));
  EXPECT_NE(sampleDimension(pixelSeed(0, 0, 0), 0, 0), sampleDimension(pixelSeed(0, 0, 1), 0, 0));
}

// An Owen-scrambled (0,2)-sequence: the first 2^k points of any 2-D pair of the same group are
// stratified in every elementary interval of area 2^-k, and each 1-D projection has exactly one
// point per 1/2^k interval.
TEST(Sampler, FirstPowerOfTwoPointsAreStratified) {
  const uint32_t seed = pixelSeed(17, 29, 3);
  for (int log2n : {4, 6, 8}) {
    const uint32_t n = 1u << log2n;
    for (uint32_t dim = 0; dim < 8; ++dim) {
      std::set<uint32_t> cells;
      for (uint32_t i = 0; i < n; ++i) cells.insert(uint32_t(sampleDimension(seed, i, dim) * n));
      EXPECT_EQ(cells.size(), n) << "dimension " << dim << " n " << n;
    }
    // 2-D stratification of dimensions (0,1) in square-ish elementary intervals.
    for (int bx = 0; bx <= log2n; ++bx) {
      const int by = log2n - bx;
      std::set<uint64_t> cells;
      for (uint32_t i = 0; i < n; ++i) {
        uint64_t cx = uint64_t(sampleDimension(seed, i, 0) * float(1u << bx));
        uint64_t cy = uint64_t(sampleDimension(seed, i, 1) * float(1u << by));
        cells.insert(cx << 32 | cy);
      }
      EXPECT_EQ(cells.size(), n) << "interval 2^" << bx << " x 2^" << by;
    }
  }
}

TEST(Sampler, MeanConvergesFasterThanRandom) {
  // Integrate f(x, y) = x * y over the unit square (exact 1/4) with 1024 points.
  double sum = 0;
  const uint32_t n = 1024;
  for (uint32_t i = 0; i < n; ++i)
    sum += double(sampleDimension(7, i, 4)) * double(sampleDimension(7, i, 5));
  EXPECT_NEAR(sum / n, 0.25, 2e-3);
}

}  // namespace
}  // namespace illum
