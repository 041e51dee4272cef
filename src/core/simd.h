// Eight-lane SIMD types on GCC/Clang vector extensions, and the few functions the shading
// kernels need. Every operation is an IEEE-exact lane-wise add, multiply, divide, square root,
// compare or select (no FMA contraction, no approximations), so the baseline SSE2 build, an
// AVX2 or AVX-512 clone and a scalar loop give the same bits. The one transcendental, sincos,
// is our own polynomial for the same reason.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

namespace illum::simd {

inline constexpr int kWidth = 8;

// The clone of each kernel that runs: the best the CPU has, unless ILLUM_SIMD asks for a lower
// one ("baseline" or "avx2", for the cross-ISA identity tests). The AVX-512 clone is the AVX2
// clone's code compiled for AVX-512 (the same eight lanes, with its masks and 32 registers):
// the lanes' operations are the same IEEE operations, so every clone gives the same bits.
enum class KernelIsa { Baseline, Avx2, Avx512 };
inline KernelIsa kernelIsa() {
  static const KernelIsa isa = [] {
    const char* v = std::getenv("ILLUM_SIMD");
    const std::string_view asked = v ? v : "";
    if (asked == "baseline" || !__builtin_cpu_supports("avx2")) return KernelIsa::Baseline;
    const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                        __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq");
    return avx512 && asked != "avx2" ? KernelIsa::Avx512 : KernelIsa::Avx2;
  }();
  return isa;
}
// Whether the kernels run an AVX2 clone or better (the code paths that use AVX2 intrinsics).
inline bool kernelsUseAvx2() { return kernelIsa() != KernelIsa::Baseline; }
// The clone of a kernel that kernelIsa() chooses, given its three clones.
template <typename F>
F kernelClone(F avx512, F avx2, F baseline) {
  switch (kernelIsa()) {
    case KernelIsa::Avx512:
      return avx512;
    case KernelIsa::Avx2:
      return avx2;
    case KernelIsa::Baseline:
      break;
  }
  return baseline;
}

// The target of the AVX-512 clones.
#define ILLUM_TARGET_AVX512 __attribute__((target("avx2,avx512f,avx512vl,avx512bw,avx512dq")))

// Every function taking or returning vectors is forced inline: kernels are cloned per ISA
// (target_clones), and a call across clones would pass vectors under two different ABIs.
#define ILLUM_SIMD_INLINE inline __attribute__((always_inline))

typedef float vf __attribute__((vector_size(4 * kWidth)));
typedef int32_t vi __attribute__((vector_size(4 * kWidth)));
typedef uint32_t vu __attribute__((vector_size(4 * kWidth)));

ILLUM_SIMD_INLINE vf splat(float x) { return vf{} + x; }
ILLUM_SIMD_INLINE vi splati(int32_t x) { return vi{} + x; }
ILLUM_SIMD_INLINE vf select(vi mask, vf a, vf b) { return mask ? a : b; }
ILLUM_SIMD_INLINE vi select(vi mask, vi a, vi b) { return mask ? a : b; }
ILLUM_SIMD_INLINE vf min(vf a, vf b) { return a < b ? a : b; }
ILLUM_SIMD_INLINE vf max(vf a, vf b) { return a > b ? a : b; }
ILLUM_SIMD_INLINE vf abs(vf a) { return (vf)((vu)a & 0x7fffffffu); }
ILLUM_SIMD_INLINE vf sqrt(vf a) {
  vf r;
  for (int k = 0; k < kWidth; ++k) r[k] = __builtin_sqrtf(a[k]);
  return r;
}
// sqrt(max(a, 0)).
ILLUM_SIMD_INLINE vf safeSqrt(vf a) { return sqrt(max(a, splat(0.0f))); }
// The two halves ORed, then their two 64-bit words: five instructions with AVX2. (A loop over
// the lanes became eight extractions and ORs inside the kernels' search loops.)
ILLUM_SIMD_INLINE bool anyTrue(vi m) {
  typedef int64_t v4l __attribute__((vector_size(32)));
  const v4l w = (v4l)m;
  const auto halves = __builtin_shufflevector(w, w, 0, 1) | __builtin_shufflevector(w, w, 2, 3);
  return (halves[0] | halves[1]) != 0;
}

// The Taylor polynomials of sincos on [-pi/4, pi/4] for r and r2 = r * r, for lanes or one
// value (the same operations, so the same bits).
template <typename F>
ILLUM_SIMD_INLINE F sinPolynomial(F r, F r2) {
  return r * (1.0f +
              r2 * (-1.0f / 6 +
                    r2 * (1.0f / 120 +
                          r2 * (-1.0f / 5040 + r2 * (1.0f / 362880 + r2 * (-1.0f / 39916800))))));
}
template <typename F>
ILLUM_SIMD_INLINE F cosPolynomial(F r2) {
  return 1.0f +
         r2 * (-0.5f + r2 * (1.0f / 24 +
                             r2 * (-1.0f / 720 + r2 * (1.0f / 40320 + r2 * (-1.0f / 3628800)))));
}
inline constexpr float kHalfPiF = 1.57079632679489662f, kTwoOverPiF = 2.0f / 3.14159265358979324f;

// sin and cos of x for |x| < 400: the argument is brought to [-pi/4, pi/4] by the nearest
// multiple of pi/2, then Taylor polynomials to degree 11/10 (error below 1e-7 there) in Horner
// form. (Accurate to a few ulps near 0 and for the moderate arguments sampling uses.)
ILLUM_SIMD_INLINE void sincos(vf x, vf* s, vf* c) {
  // Quadrant q in {-1, 0, 1, 2}: x = q pi/2 + r with |r| <= pi/4.
  const vf q =
      (vf) __builtin_convertvector(__builtin_convertvector(x * kTwoOverPiF + 256.5f, vi) - 256, vf);
  const vf r = x - q * kHalfPiF;
  const vf r2 = r * r;
  const vf sr = sinPolynomial(r, r2), cr = cosPolynomial(r2);
  const vi qi = __builtin_convertvector(q, vi) & 3;
  // q mod 4: 0 -> (s, c), 1 -> (c, -s), 2 -> (-s, -c), 3 -> (-c, s).
  *s = select(qi == 0, sr, select(qi == 1, cr, select(qi == 2, -sr, -cr)));
  *c = select(qi == 0, cr, select(qi == 1, -sr, select(qi == 2, -cr, sr)));
}

// sincos of one value, the lanes' bits: for scalar code whose results a kernel repeats (the
// environment map's directions, lights/environment.cpp).
inline void sincos(float x, float* s, float* c) {
  const float q = float(int32_t(x * kTwoOverPiF + 256.5f) - 256);
  const float r = x - q * kHalfPiF;
  const float r2 = r * r;
  const float sr = sinPolynomial(r, r2), cr = cosPolynomial(r2);
  switch (int32_t(q) & 3) {
    case 0:
      *s = sr, *c = cr;
      break;
    case 1:
      *s = cr, *c = -sr;
      break;
    case 2:
      *s = -sr, *c = -cr;
      break;
    default:
      *s = -cr, *c = sr;
      break;
  }
}

// atan of t in [0, 1] (Cephes' atanf: below tan(pi/8) its polynomial, above it pi/4 plus the
// polynomial of (t - 1) / (t + 1)); relative error about 1e-7. For lanes or one value.
template <typename F, typename Select>
ILLUM_SIMD_INLINE F atanUnit(F t, Select select) {
  const auto high = t > 0.4142135623730950f;
  const F z = select(high, (t - 1.0f) / (t + 1.0f), t);
  const F z2 = z * z;
  const F p = (((8.05374449538e-2f * z2 - 1.38776856032e-1f) * z2 + 1.99777106478e-1f) * z2 -
               3.33329491539e-1f) *
                  z2 * z +
              z;
  return select(high, 0.785398163397448310f + p, p);
}
// asin of z in [0, 0.5] (Cephes' asinf polynomial); relative error about 2.5e-7.
template <typename F>
ILLUM_SIMD_INLINE F asinHalf(F z) {
  const F z2 = z * z;
  return ((((4.2163199048e-2f * z2 + 2.4181311049e-2f) * z2 + 4.5470025998e-2f) * z2 +
           7.4953002686e-2f) *
              z2 +
          1.6666752422e-1f) *
             z2 * z +
         z;
}

// atan2(y, x) and acos(x) of lanes, for the environment map's lookups (lights/environment.h):
// IEEE operations only, as sincos, with scalar twins below that give the same bits. atan2 is
// within about 2e-7 of libm's (0 where x and y are both 0); acos within about 3e-7 on [-1, 1].
ILLUM_SIMD_INLINE vf atan2(vf y, vf x) {
  auto sel = [](vi m, vf a, vf b) { return select(m, a, b); };
  const vf ax = abs(x), ay = abs(y);
  const vi swap = ay > ax;
  const vf num = select(swap, ax, ay), den = select(swap, ay, ax);
  const vf t = select(den > 0.0f, num / den, splat(0.0f));
  vf a = atanUnit(t, sel);
  a = select(swap, 1.57079632679489662f - a, a);
  a = select(x < 0.0f, 3.14159265358979324f - a, a);
  return select(y < 0.0f, -a, a);
}
ILLUM_SIMD_INLINE vf acos(vf x) {
  const vf ax = min(abs(x), splat(1.0f));
  // |x| <= 0.5: pi/2 - asin(|x|); above: 2 asin(sqrt((1 - |x|) / 2)). Then x < 0: pi - that.
  const vi high = ax > 0.5f;
  const vf z = select(high, sqrt((1.0f - ax) * 0.5f), ax);
  const vf s = asinHalf(z);
  const vf a = select(high, 2.0f * s, 1.57079632679489662f - s);
  return select(x < 0.0f, 3.14159265358979324f - a, a);
}

inline float atan2(float y, float x) {
  auto sel = [](bool m, float a, float b) { return m ? a : b; };
  const float ax = std::fabs(x), ay = std::fabs(y);
  const bool swap = ay > ax;
  const float num = swap ? ax : ay, den = swap ? ay : ax;
  const float t = den > 0.0f ? num / den : 0.0f;
  float a = atanUnit(t, sel);
  a = swap ? 1.57079632679489662f - a : a;
  a = x < 0.0f ? 3.14159265358979324f - a : a;
  return y < 0.0f ? -a : a;
}
inline float acos(float x) {
  const float ax = std::min(std::fabs(x), 1.0f);
  const bool high = ax > 0.5f;
  const float z = high ? std::sqrt((1.0f - ax) * 0.5f) : ax;
  const float s = asinHalf(z);
  const float a = high ? 2.0f * s : 1.57079632679489662f - s;
  return x < 0.0f ? 3.14159265358979324f - a : a;
}

}  // namespace illum::simd
