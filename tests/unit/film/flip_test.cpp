#include "film/flip.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace illum {
namespace {

struct Rgb {
  std::vector<float> planes[3];
  const float* ptr[3];
  Rgb(int w, int h, float r, float g, float b) {
    const float v[3] = {r, g, b};
    for (int c = 0; c < 3; ++c) {
      planes[c].assign(size_t(w) * size_t(h), v[c]);
      ptr[c] = planes[c].data();
    }
  }
};

double srgbEncode(double v) {
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

// A smooth colourful image with edges, in [0, 1].
Rgb pattern(int w, int h) {
  Rgb img(w, h, 0, 0, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * size_t(w) + size_t(x);
      const double u = double(x) / w, v = double(y) / h;
      img.planes[0][i] = float(0.2 + 0.6 * u);
      img.planes[1][i] = float(0.3 + 0.4 * v);
      img.planes[2][i] = (x / 8 + y / 8) % 2 ? 0.8f : 0.2f;
    }
  return img;
}

TEST(Flip, IdenticalImagesHaveZeroError) {
  Rgb a = pattern(48, 40);
  FlipResult ldr = ldrFlip(a.ptr, a.ptr, 48, 40);
  EXPECT_EQ(ldr.mean, 0.0);
  EXPECT_EQ(ldr.max, 0.0);
  FlipResult hdr = hdrFlip(a.ptr, a.ptr, 48, 40);
  EXPECT_EQ(hdr.mean, 0.0);
  EXPECT_EQ(hdr.max, 0.0);
  EXPECT_TRUE(hdr.hdr);
  EXPECT_GE(hdr.exposures, 2);
}

TEST(Flip, ErrorRisesWithTheDifference) {
  const int w = 64, h = 48;
  Rgb ref = pattern(w, h);
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  std::vector<float> n[3];
  for (auto& p : n) {
    p.resize(size_t(w) * size_t(h));
    for (float& v : p) v = noise(rng);
  }
  double previousLdr = 0, previousHdr = 0;
  for (float amount : {0.01f, 0.03f, 0.1f, 0.3f}) {
    Rgb test = ref;
    for (int c = 0; c < 3; ++c) {
      for (size_t i = 0; i < test.planes[c].size(); ++i)
        test.planes[c][i] = std::clamp(ref.planes[c][i] * (1 + amount * n[c][i]), 0.0f, 1.0f);
      test.ptr[c] = test.planes[c].data();
    }
    const double ldr = ldrFlip(ref.ptr, test.ptr, w, h).mean;
    const double hdr = hdrFlip(ref.ptr, test.ptr, w, h).mean;
    EXPECT_GT(ldr, previousLdr) << amount;
    EXPECT_GT(hdr, previousHdr) << amount;
    EXPECT_LE(ldr, 1.0);
    previousLdr = ldr, previousHdr = hdr;
  }
}

// Two constant grey images: the CSF filters (normalised) leave a constant unchanged and the
// edge and point detectors (zero-sum) give 0, so FLIP reduces to the colour pipeline of one
// pair of colours, computed here in closed form from the paper's formulas and constants.
TEST(Flip, ConstantGreysMatchTheClosedForm) {
  // Linear greys 0.216 = 0.6^3 and 0.125 = 0.5^3: L* = 116 * 0.6 - 16 = 53.6 and
  // 116 * 0.5 - 16 = 42 (a* = b* = 0 for grey), so HyAB = |dL*| = 11.6.
  const double lin1 = 0.216, lin2 = 0.125;
  Rgb a(32, 32, float(srgbEncode(lin1)), float(srgbEncode(lin1)), float(srgbEncode(lin1)));
  Rgb b(32, 32, float(srgbEncode(lin2)), float(srgbEncode(lin2)), float(srgbEncode(lin2)));

  // cmax: HyAB of Hunt-adjusted L*a*b* of pure green and pure blue (FLIP §4.3), from the sRGB
  // primaries' XYZ (rows of the Rec.709 matrix) and the D65 white.
  const double white[3] = {0.950428545, 1.0, 1.088900371};
  const auto lab = [&](const double xyz[3], double out[3]) {
    const auto f = [](double t) {
      const double d = 6.0 / 29.0;
      return t > d * d * d ? std::cbrt(t) : t / (3 * d * d) + 4.0 / 29.0;
    };
    const double fx = f(xyz[0] / white[0]), fy = f(xyz[1] / white[1]), fz = f(xyz[2] / white[2]);
    out[0] = 116 * fy - 16;
    out[1] = 0.01 * out[0] * 500 * (fx - fy);  // Hunt-adjusted
    out[2] = 0.01 * out[0] * 200 * (fy - fz);
  };
  const double greenXyz[3] = {0.3575761, 0.7151522, 0.1191920};
  const double blueXyz[3] = {0.1804375, 0.0721750, 0.9503041};
  double g[3], bl[3];
  lab(greenXyz, g);
  lab(blueXyz, bl);
  const double hyabMax = std::fabs(g[0] - bl[0]) + std::hypot(g[1] - bl[1], g[2] - bl[2]);
  const double cmax = std::pow(hyabMax, 0.7);
  const double e = std::pow(11.6, 0.7);
  ASSERT_LT(e, 0.4 * cmax);  // below pc * cmax: the linear part of the redistribution
  const double expected = 0.95 / (0.4 * cmax) * e;
  // By hand: HyAB(green, blue) = 55.44 + 147.86 = 203.3, cmax = 203.3^0.7 = 41.27,
  // 11.6^0.7 = 5.561, 0.95 * 5.561 / (0.4 * 41.27) = 0.320.
  EXPECT_NEAR(hyabMax, 203.3, 0.1);
  EXPECT_NEAR(expected, 0.320, 0.001);

  FlipResult r = ldrFlip(a.ptr, b.ptr, 32, 32);
  EXPECT_NEAR(r.mean, expected, 1e-4);
  EXPECT_NEAR(r.max, expected, 1e-4);
  EXPECT_NEAR(r.median, expected, 1e-4);
  // Symmetric in the two images.
  EXPECT_NEAR(ldrFlip(b.ptr, a.ptr, 32, 32).mean, expected, 1e-4);
}

// HDR-FLIP's exposure range (HDR-FLIP §3): start maps the largest luminance, stop the median,
// to 0.85 under the ACES curve y = (k0 x^2 + k1 x) / (k3 x^2 + k4 x + k5).
TEST(Flip, HdrExposureRangeFromTheReference) {
  Rgb img(4, 1, 1, 1, 1);
  for (int c = 0; c < 3; ++c) img.planes[c] = {0.5f, 1.0f, 2.0f, 8.0f};
  for (int c = 0; c < 3; ++c) img.ptr[c] = img.planes[c].data();
  double start, stop;
  flipExposureRange(img.ptr, 4, FlipToneMapper::Aces, start, stop);
  const double k0 = 0.36 * 2.51, k1 = 0.6 * 0.03, k3 = 0.36 * 2.43, k4 = 0.6 * 0.59, k5 = 0.14;
  const auto aces = [&](double x) { return (k0 * x * x + k1 * x) / (k3 * x * x + k4 * x + k5); };
  EXPECT_NEAR(aces(8.0 * std::exp2(start)), 0.85, 1e-9);
  // For an even count the median is the upper middle value (2 of {0.5, 1, 2, 8}).
  EXPECT_NEAR(aces(2.0 * std::exp2(stop)), 0.85, 1e-9);
  EXPECT_NEAR(stop - start, 2.0, 1e-9);  // 8 / 2 = two stops
}

TEST(Flip, ErrorMapIsMagma) {
  FlipResult r;
  r.width = 2, r.height = 1;
  r.errors = {0.0f, 1.0f};
  ImageRGBA map = flipErrorMap(r);
  EXPECT_LT(map.at(0, 0)[0], 0.01f);  // magma starts near black
  EXPECT_GT(map.at(1, 0)[0], 0.98f);  // and ends near (0.987, 0.991, 0.750)
  EXPECT_GT(map.at(1, 0)[1], 0.98f);
  EXPECT_NEAR(map.at(1, 0)[2], 0.7495f, 1e-3f);
  EXPECT_EQ(map.at(1, 0)[3], 1.0f);
}

}  // namespace
}  // namespace illum
