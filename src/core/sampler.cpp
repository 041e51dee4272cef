#include "core/sampler.h"

#include <immintrin.h>

namespace illum::sobol_detail {

__attribute__((target("avx2"))) void groupPairAvx2(uint32_t pixelSeed, uint32_t index,
                                                   uint32_t group, float out[8]) {
  using simd::vf;
  using simd::vu;
  const vu lane = {0, 1, 2, 3, 4, 5, 6, 7};
  const vu component = lane & 3u;
  // groupSeed(), nestedUniformScramble() and groupSample()'s component seed, per lane.
  const vu seed = hashCombineOf(vu{} + mixBits(pixelSeed), vu(group + (lane >> 2)));
  const vu shuffled = reverseBitsOf(laineKarrasOf(reverseBitsOf(vu{} + index), seed));
  const vu componentSeed = mixBits(vu(seed ^ ((component + 1) * 0x9e3779b9u)));
  // sobolReversed(shuffled, component): each lane's byte tables (component 0, van der Corput,
  // is the index itself).
  const int* tables = reinterpret_cast<const int*>(&kByteTables.t[0][0][0]);
  __m256i x, c;
  __builtin_memcpy(&x, &shuffled, sizeof x);
  __builtin_memcpy(&c, &component, sizeof c);
  const __m256i base = _mm256_slli_epi32(c, 10);  // component * 4 tables * 256 entries
  const __m256i byte = _mm256_set1_epi32(0xff);
  __m256i sob = _mm256_setzero_si256();
  for (int b = 0; b < 4; ++b) {
    const __m256i value = _mm256_and_si256(_mm256_srli_epi32(x, 8 * b), byte);
    const __m256i at = _mm256_add_epi32(base, _mm256_add_epi32(value, _mm256_set1_epi32(256 * b)));
    sob = _mm256_xor_si256(sob, _mm256_i32gather_epi32(tables, at, 4));
  }
  vu sobol;
  __builtin_memcpy(&sobol, &sob, sizeof sobol);
  sobol = component == 0 ? shuffled : sobol;
  const vu bits = reverseBitsOf(laineKarrasOf(sobol, componentSeed));
  // toUnitFloat(): 2^-32, kept strictly below one.
  const vf v = __builtin_convertvector(bits, vf) * 2.3283064365386963e-10f;
  const vf r = v < 0x1.fffffep-1f ? v : vf{} + 0x1.fffffep-1f;
  __builtin_memcpy(out, &r, sizeof r);
}

}  // namespace illum::sobol_detail
