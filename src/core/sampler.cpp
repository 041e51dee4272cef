#include "core/sampler.h"

namespace illum::sobol_detail {

namespace {

// The lane code, forced inline into the AVX2 function below (core/simd.h: a call passing
// vectors from an AVX2 function to one without would change the ABI, which Clang rejects).
ILLUM_SIMD_INLINE void groupPair(uint32_t pixelSeed, uint32_t index, uint32_t group, float out[8]) {
  using simd::vf;
  using simd::vu;
  const vu lane = {0, 1, 2, 3, 4, 5, 6, 7};
  const vu component = lane & 3u;
  // groupSeed(), nestedUniformScramble() and groupSample()'s component seed, per lane.
  const vu seed = hashCombineOf(vu{} + mixBits(pixelSeed), vu(group + (lane >> 2)));
  const vu shuffled = reverseBitsOf(laineKarrasOf(reverseBitsOf(vu{} + index), seed));
  const vu componentSeed = mixBits(vu(seed ^ ((component + 1) * 0x9e3779b9u)));
  // sobolReversed(shuffled, component) per lane, from the byte tables in scalar loads (AVX2
  // gathers are slower on AMD's cores); component 0, van der Corput, is the index itself.
  alignas(32) uint32_t sob[8];
  for (int g = 0; g < 2; ++g) {
    const uint32_t x = shuffled[4 * g];
    sob[4 * g] = x;
    for (int c = 1; c < 4; ++c) sob[4 * g + c] = sobolReversed(x, c);
  }
  vu sobol;
  __builtin_memcpy(&sobol, sob, sizeof sobol);
  const vu bits = reverseBitsOf(laineKarrasOf(sobol, componentSeed));
  // toUnitFloat(): 2^-32, kept strictly below one.
  const vf v = __builtin_convertvector(bits, vf) * 2.3283064365386963e-10f;
  const vf r = v < 0x1.fffffep-1f ? v : vf{} + 0x1.fffffep-1f;
  __builtin_memcpy(out, &r, sizeof r);
}

}  // namespace

__attribute__((target("avx2"))) void groupPairAvx2(uint32_t pixelSeed, uint32_t index,
                                                   uint32_t group, float out[8]) {
  groupPair(pixelSeed, index, group, out);
}

}  // namespace illum::sobol_detail
