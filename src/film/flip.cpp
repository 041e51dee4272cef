#include "film/flip.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>

#include "core/srgb.h"
#include "film/magma.h"

namespace illum {
namespace {

constexpr double kPi = 3.14159265358979323846;

// FLIP §4.3 and §6: colour-error exponent, feature-error exponent, and the redistribution of
// colour errors (errors up to pc * cmax map to [0, pt], the rest to (pt, 1]).
constexpr double kQc = 0.7, kQf = 0.5, kPc = 0.4, kPt = 0.95;
// FLIP §5: peak-to-trough width of the human edge detector, in degrees (= 2 standard deviations).
constexpr double kEdgeWidthDegrees = 0.082;
// HDR-FLIP §3: the tone-mapped value the largest (start) and median (stop) luminance reach.
constexpr double kToneMapTarget = 0.85;
// HDR-FLIP clamps HDR inputs to [0, 2^16].
constexpr float kHdrMax = 65536.0f;

// FLIP §4.1: the contrast sensitivity of each opponent channel as a sum of two Gaussians in the
// spatial domain, a1 sqrt(pi/b1) exp(-pi^2 x^2/b1) + a2 sqrt(pi/b2) exp(-pi^2 x^2/b2), x in
// degrees (the achromatic and red-green ones have a single term).
struct CsfGaussians {
  double a1, b1, a2, b2;
};
constexpr CsfGaussians kCsfAchromatic{1.0, 0.0047, 0.0, 1e-5};
constexpr CsfGaussians kCsfRedGreen{1.0, 0.0053, 0.0, 1e-5};
constexpr CsfGaussians kCsfBlueYellow{34.1, 0.04, 13.5, 0.025};
constexpr double kCsfLargestB = 0.04;

// Linear sRGB (Rec.709 primaries) to CIE XYZ, D65, in exact rational form.
constexpr double kRgbToXyz[3][3] = {
    {10135552.0 / 24577794.0, 8788810.0 / 24577794.0, 4435075.0 / 24577794.0},
    {2613072.0 / 12288897.0, 8788810.0 / 12288897.0, 887015.0 / 12288897.0},
    {1425312.0 / 73733382.0, 8788810.0 / 73733382.0, 70074185.0 / 73733382.0}};

using Matrix3 = std::array<std::array<double, 3>, 3>;

Matrix3 inverse(const double m[3][3]) {
  const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  Matrix3 r;
  r[0][0] = (m[1][1] * m[2][2] - m[1][2] * m[2][1]) / det;
  r[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) / det;
  r[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) / det;
  r[1][0] = (m[1][2] * m[2][0] - m[1][0] * m[2][2]) / det;
  r[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) / det;
  r[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) / det;
  r[2][0] = (m[1][0] * m[2][1] - m[1][1] * m[2][0]) / det;
  r[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) / det;
  r[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) / det;
  return r;
}

struct ColorSpace {
  Matrix3 xyzToRgb = inverse(kRgbToXyz);
  // D65 white in XYZ: the image of RGB (1, 1, 1).
  double white[3] = {kRgbToXyz[0][0] + kRgbToXyz[0][1] + kRgbToXyz[0][2], 1.0,
                     kRgbToXyz[2][0] + kRgbToXyz[2][1] + kRgbToXyz[2][2]};
};
const ColorSpace& colorSpace() {
  static const ColorSpace cs;
  return cs;
}

inline void rgbToXyz(double r, double g, double b, double xyz[3]) {
  for (int i = 0; i < 3; ++i)
    xyz[i] = kRgbToXyz[i][0] * r + kRgbToXyz[i][1] * g + kRgbToXyz[i][2] * b;
}

// CIE L*a*b* companding.
inline double labF(double t) {
  constexpr double d = 6.0 / 29.0;
  return t > d * d * d ? std::cbrt(t) : t / (3.0 * d * d) + 4.0 / 29.0;
}

// Linear RGB in [0, 1] to Hunt-adjusted L*a*b* (FLIP §4.2: a* and b* scaled by 0.01 L*).
inline void huntLab(double r, double g, double b, float out[3]) {
  const ColorSpace& cs = colorSpace();
  double xyz[3];
  rgbToXyz(r, g, b, xyz);
  const double fx = labF(xyz[0] / cs.white[0]), fy = labF(xyz[1]), fz = labF(xyz[2] / cs.white[2]);
  const double L = 116.0 * fy - 16.0;
  out[0] = float(L);
  out[1] = float(0.01 * L * 500.0 * (fx - fy));
  out[2] = float(0.01 * L * 200.0 * (fy - fz));
}

inline double hyab(const float a[3], const float b[3]) {
  const double dL = double(a[0]) - b[0], da = double(a[1]) - b[1], db = double(a[2]) - b[2];
  return std::fabs(dL) + std::sqrt(da * da + db * db);
}

// The largest colour error, between Hunt-adjusted green and blue (FLIP §4.3), to the power qc.
double maxColorError() {
  float green[3], blue[3];
  huntLab(0, 1, 0, green);
  huntLab(0, 0, 1, blue);
  return std::pow(hyab(green, blue), kQc);
}

// --- Separable filtering with clamp-to-edge borders (as the reference pads by replication).

template <typename Fn>
void forRows(int height, const Fn& fn) {
  tbb::parallel_for(tbb::blocked_range<int>(0, height, 8), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y < r.end(); ++y) fn(y);
  });
}

// out(x, y) = sum_j k[j] in(clamp(x + j - r), y).
void convolveRows(const float* in, float* out, int w, int h, const std::vector<float>& k) {
  const int r = int(k.size() / 2);
  forRows(h, [&](int y) {
    const float* row = in + size_t(y) * size_t(w);
    float* o = out + size_t(y) * size_t(w);
    for (int x = 0; x < w; ++x) {
      float sum = 0;
      if (x >= r && x + r < w) {
        const float* p = row + (x - r);
        for (size_t j = 0; j < k.size(); ++j) sum += k[j] * p[j];
      } else {
        for (int j = -r; j <= r; ++j) sum += k[size_t(j + r)] * row[std::clamp(x + j, 0, w - 1)];
      }
      o[x] = sum;
    }
  });
}

// out(x, y) = weight * sum_j k[j] in(x, clamp(y + j - r)), added to out when `accumulate`.
void convolveColumns(const float* in, float* out, int w, int h, const std::vector<float>& k,
                     float weight = 1.0f, bool accumulate = false) {
  const int r = int(k.size() / 2);
  forRows(h, [&](int y) {
    float* o = out + size_t(y) * size_t(w);
    if (!accumulate) std::fill(o, o + w, 0.0f);
    for (int j = -r; j <= r; ++j) {
      const float kj = weight * k[size_t(j + r)];
      const float* row = in + size_t(std::clamp(y + j, 0, h - 1)) * size_t(w);
      for (int x = 0; x < w; ++x) o[x] += kj * row[x];
    }
  });
}

std::vector<float> normalized(std::vector<float> k) {
  double sum = 0;
  for (float v : k) sum += v;
  for (float& v : k) v = float(v / sum);
  return k;
}

// Samples of exp(-pi^2 x^2 / b) at x = i / ppd, |i| <= radius, and their sum.
std::vector<float> csfGaussian(double b, double ppd, int radius, double& sum) {
  std::vector<float> k(size_t(2 * radius + 1));
  sum = 0;
  for (int i = -radius; i <= radius; ++i) {
    const double x = double(i) / ppd;
    const double v = std::exp(-kPi * kPi * x * x / b);
    k[size_t(i + radius)] = float(v);
    sum += v;
  }
  return k;
}

// One CSF filter as at most two separable Gaussians with weights (the 2D kernel normalised to
// sum 1, as the paper's, is the weighted sum of the normalised outer products).
struct CsfFilter {
  std::vector<float> first, second;
  float firstWeight = 1, secondWeight = 0;
};

CsfFilter csfFilter(const CsfGaussians& g, double ppd, int radius) {
  CsfFilter f;
  double s1, s2;
  std::vector<float> k1 = csfGaussian(g.b1, ppd, radius, s1);
  std::vector<float> k2 = csfGaussian(g.b2, ppd, radius, s2);
  const double w1 = g.a1 * std::sqrt(kPi / g.b1) * s1 * s1;
  const double w2 = g.a2 * std::sqrt(kPi / g.b2) * s2 * s2;
  f.first = normalized(std::move(k1));
  f.second = normalized(std::move(k2));
  f.firstWeight = float(w1 / (w1 + w2));
  f.secondWeight = float(w2 / (w1 + w2));
  return f;
}

// FLIP §5: the Gaussian (sd = w/2 degrees), its first derivative (edges) and its second
// derivative (points), each derivative with its positive weights scaled to sum 1 and its
// negative ones to -1. The paper's 2D kernels are these times the normalised Gaussian across.
struct FeatureFilters {
  std::vector<float> gaussian, edge, point;
};

std::vector<float> balanced(std::vector<double> k) {
  double positive = 0, negative = 0;
  for (double v : k) (v > 0 ? positive : negative) += v;
  std::vector<float> out(k.size());
  for (size_t i = 0; i < k.size(); ++i)
    out[i] = float(k[i] > 0 ? k[i] / positive : k[i] < 0 ? -k[i] / negative : 0.0);
  return out;
}

FeatureFilters featureFilters(double ppd) {
  const double sd = 0.5 * kEdgeWidthDegrees * ppd;
  const int radius = int(std::ceil(3.0 * sd));
  std::vector<double> g, d1, d2;
  for (int i = -radius; i <= radius; ++i) {
    const double x = i, gi = std::exp(-(x * x) / (2.0 * sd * sd));
    g.push_back(gi);
    d1.push_back(-x * gi);
    d2.push_back((x * x / (sd * sd) - 1.0) * gi);
  }
  FeatureFilters f;
  f.gaussian = normalized(std::vector<float>(g.begin(), g.end()));
  f.edge = balanced(d1);
  f.point = balanced(d2);
  return f;
}

using Plane = std::vector<float>;

// Everything one LDR-FLIP evaluation needs, allocated once and reused across HDR exposures.
struct FlipWorkspace {
  int w = 0, h = 0;
  CsfFilter csf[3];
  FeatureFilters features;
  double cmax = 0;
  Plane opponent[3], filtered[3], luminance, temp[3];
  Plane lab[2][3], edges[2], points[2];
  Plane colorError;

  FlipWorkspace(int width, int height, double ppd) : w(width), h(height) {
    const int csfRadius = int(std::ceil(3.0 * std::sqrt(kCsfLargestB / (2.0 * kPi * kPi)) * ppd));
    csf[0] = csfFilter(kCsfAchromatic, ppd, csfRadius);
    csf[1] = csfFilter(kCsfRedGreen, ppd, csfRadius);
    csf[2] = csfFilter(kCsfBlueYellow, ppd, csfRadius);
    features = featureFilters(ppd);
    cmax = maxColorError();
    const size_t n = size_t(w) * size_t(h);
    for (Plane* p : {&opponent[0], &opponent[1], &opponent[2], &filtered[0], &filtered[1],
                     &filtered[2], &luminance, &temp[0], &temp[1], &temp[2], &edges[0], &edges[1],
                     &points[0], &points[1], &colorError})
      p->resize(n);
    for (auto& image : lab)
      for (Plane& p : image) p.resize(n);
  }

  // Linear RGB in [0, 1] -> Hunt-adjusted L*a*b* of the CSF-filtered image (lab[which]) and the
  // edge and point magnitudes of its achromatic channel (edges/points[which]).
  void prepare(const float* const rgb[3], int which) {
    const ColorSpace& cs = colorSpace();
    const size_t n = size_t(w) * size_t(h);
    // YCxCz (FLIP §4.1: linearised CIELAB); the feature pipeline's luminance is y = Y / Yw.
    forRows(h, [&](int y) {
      for (size_t i = size_t(y) * size_t(w), e = i + size_t(w); i < e; ++i) {
        double xyz[3];
        rgbToXyz(rgb[0][i], rgb[1][i], rgb[2][i], xyz);
        const double xn = xyz[0] / cs.white[0], yn = xyz[1], zn = xyz[2] / cs.white[2];
        opponent[0][i] = float(116.0 * yn - 16.0);
        opponent[1][i] = float(500.0 * (xn - yn));
        opponent[2][i] = float(200.0 * (yn - zn));
        luminance[i] = float(yn);
      }
    });
    for (int c = 0; c < 3; ++c) {
      const CsfFilter& f = csf[c];
      convolveRows(opponent[c].data(), temp[0].data(), w, h, f.first);
      convolveColumns(temp[0].data(), filtered[c].data(), w, h, f.first, f.firstWeight);
      if (f.secondWeight > 0) {
        convolveRows(opponent[c].data(), temp[0].data(), w, h, f.second);
        convolveColumns(temp[0].data(), filtered[c].data(), w, h, f.second, f.secondWeight, true);
      }
    }
    // Back to linear RGB, clamped to the unit cube (FLIP §4.1), then Hunt-adjusted L*a*b*.
    forRows(h, [&](int y) {
      for (size_t i = size_t(y) * size_t(w), e = i + size_t(w); i < e; ++i) {
        const double yn = (double(filtered[0][i]) + 16.0) / 116.0;
        const double X = (yn + filtered[1][i] / 500.0) * cs.white[0];
        const double Z = (yn - filtered[2][i] / 200.0) * cs.white[2];
        double rgbOut[3];
        for (int k = 0; k < 3; ++k)
          rgbOut[k] = std::clamp(
              cs.xyzToRgb[k][0] * X + cs.xyzToRgb[k][1] * yn + cs.xyzToRgb[k][2] * Z, 0.0, 1.0);
        float lab3[3];
        huntLab(rgbOut[0], rgbOut[1], rgbOut[2], lab3);
        for (int k = 0; k < 3; ++k) lab[which][k][i] = lab3[k];
      }
    });
    // Features (FLIP §5): one horizontal pass per kernel, then the four vertical ones.
    convolveRows(luminance.data(), temp[0].data(), w, h, features.gaussian);
    convolveRows(luminance.data(), temp[1].data(), w, h, features.edge);
    convolveRows(luminance.data(), temp[2].data(), w, h, features.point);
    Plane& edgeX = opponent[0];  // free again: reused as scratch
    Plane& edgeY = opponent[1];
    Plane& pointX = opponent[2];
    Plane& pointY = filtered[0];
    convolveColumns(temp[1].data(), edgeX.data(), w, h, features.gaussian);
    convolveColumns(temp[0].data(), edgeY.data(), w, h, features.edge);
    convolveColumns(temp[2].data(), pointX.data(), w, h, features.gaussian);
    convolveColumns(temp[0].data(), pointY.data(), w, h, features.point);
    for (size_t i = 0; i < n; ++i) {
      edges[which][i] = std::sqrt(edgeX[i] * edgeX[i] + edgeY[i] * edgeY[i]);
      points[which][i] = std::sqrt(pointX[i] * pointX[i] + pointY[i] * pointY[i]);
    }
  }

  // LDR-FLIP of the two prepared images into `errors` (FLIP §4.3, §5, §6).
  void combine(float* errors) {
    const double pccmax = kPc * cmax;
    forRows(h, [&](int y) {
      for (size_t i = size_t(y) * size_t(w), e = i + size_t(w); i < e; ++i) {
        const float a[3] = {lab[0][0][i], lab[0][1][i], lab[0][2][i]};
        const float b[3] = {lab[1][0][i], lab[1][1][i], lab[1][2][i]};
        const double p = std::pow(hyab(a, b), kQc);
        const double colour =
            p < pccmax ? (kPt / pccmax) * p : kPt + ((p - pccmax) / (cmax - pccmax)) * (1.0 - kPt);
        const double feature = std::pow(std::max(std::fabs(double(edges[0][i]) - edges[1][i]),
                                                 std::fabs(double(points[0][i]) - points[1][i])) /
                                            std::sqrt(2.0),
                                        kQf);
        errors[i] = float(std::pow(colour, 1.0 - feature));
      }
    });
  }
};

void summarize(FlipResult& r) {
  const size_t n = r.errors.size();
  r.mean = r.median = r.max = 0;
  if (n == 0) return;
  double sum = 0;
  size_t maxIndex = 0;
  for (size_t i = 0; i < n; ++i) {
    sum += r.errors[i];
    if (r.errors[i] > r.errors[maxIndex]) maxIndex = i;
  }
  r.mean = sum / double(n);
  r.max = r.errors[maxIndex];
  r.maxX = int(maxIndex % size_t(r.width));
  r.maxY = int(maxIndex / size_t(r.width));
  std::vector<float> sorted = r.errors;
  auto mid = sorted.begin() + std::ptrdiff_t(n / 2);
  std::nth_element(sorted.begin(), mid, sorted.end());
  double median = *mid;
  if (n % 2 == 0) median = 0.5 * (median + *std::max_element(sorted.begin(), mid));
  r.median = median;
}

// A rational tone curve y = (k0 x^2 + k1 x + k2) / (k3 x^2 + k4 x + k5) (HDR-FLIP §3), or
// Reinhard on luminance.
struct ToneCurve {
  double k[6];
  bool reinhard = false;
};

ToneCurve toneCurve(FlipToneMapper t) {
  switch (t) {
    case FlipToneMapper::Reinhard:
      return {{0, 1, 0, 0, 1, 1}, true};
    case FlipToneMapper::Hable: {
      // Hable's filmic curve with white point 11.2 and exposure bias 2 folded in.
      const double A = 0.15, B = 0.50, C = 0.10, D = 0.20, E = 0.02, F = 0.30, W = 11.2;
      double k0 = A * F - A * E, k1 = C * B * F - B * E, k2 = 0, k3 = A * F, k4 = B * F,
             k5 = D * F * F;
      const double whiteScale = (k3 * W * W + k4 * W + k5) / (k0 * W * W + k1 * W + k2);
      return {{4 * k0 * whiteScale, 2 * k1 * whiteScale, k2 * whiteScale, 4 * k3, 2 * k4, k5}};
    }
    case FlipToneMapper::Aces:
    default:
      // Narkowicz's ACES fit with FLIP's pre-exposure of 0.6 folded into the coefficients.
      return {{0.6 * 0.6 * 2.51, 0.6 * 0.03, 0.0, 0.6 * 0.6 * 2.43, 0.6 * 0.59, 0.14}};
  }
}

// The input value the curve maps to `t`.
double toneCurveInverse(const ToneCurve& c, double t) {
  const double* k = c.k;
  if (c.reinhard) return t * k[5] / (k[1] - t * k[4]);
  const double c0 = (k[1] - k[4] * t) / (k[0] - k[3] * t);
  const double c1 = (k[2] - k[5] * t) / (k[0] - k[3] * t);
  return -0.5 * c0 + std::sqrt(0.25 * c0 * c0 - c1);
}

inline float hdrInput(float v) { return v > 0.0f ? std::min(v, kHdrMax) : 0.0f; }  // NaN -> 0

inline double luminance(double r, double g, double b) {
  return 0.2126 * r + 0.7152 * g + 0.0722 * b;
}

}  // namespace

const char* toneMapperName(FlipToneMapper t) {
  switch (t) {
    case FlipToneMapper::Aces:
      return "aces";
    case FlipToneMapper::Hable:
      return "hable";
    case FlipToneMapper::Reinhard:
      return "reinhard";
  }
  return "?";
}

bool parseToneMapper(const std::string& name, FlipToneMapper& out) {
  for (FlipToneMapper t : {FlipToneMapper::Aces, FlipToneMapper::Hable, FlipToneMapper::Reinhard})
    if (name == toneMapperName(t)) {
      out = t;
      return true;
    }
  return false;
}

FlipResult ldrFlip(const float* const referenceSrgb[3], const float* const testSrgb[3], int width,
                   int height, const FlipOptions& options) {
  FlipResult r;
  r.width = width;
  r.height = height;
  const size_t n = size_t(width) * size_t(height);
  r.errors.assign(n, 0.0f);
  if (n == 0) return r;
  FlipWorkspace ws(width, height, options.pixelsPerDegree);
  Plane linear[3];
  for (Plane& p : linear) p.resize(n);
  const float* planes[3] = {linear[0].data(), linear[1].data(), linear[2].data()};
  for (int which = 0; which < 2; ++which) {
    const float* const* srgb = which == 0 ? referenceSrgb : testSrgb;
    for (int c = 0; c < 3; ++c)
      for (size_t i = 0; i < n; ++i) {
        const float v = srgb[c][i];
        linear[c][i] = float(srgbToLinear(double(v > 0.0f ? std::min(v, 1.0f) : 0.0f)));
      }
    ws.prepare(planes, which);
  }
  ws.combine(r.errors.data());
  summarize(r);
  return r;
}

void flipExposureRange(const float* const referenceLinear[3], size_t pixels,
                       FlipToneMapper toneMapper, double& start, double& stop) {
  std::vector<float> lum(pixels);
  double largest = 0;
  for (size_t i = 0; i < pixels; ++i) {
    lum[i] = float(luminance(hdrInput(referenceLinear[0][i]), hdrInput(referenceLinear[1][i]),
                             hdrInput(referenceLinear[2][i])));
    largest = std::max(largest, double(lum[i]));
  }
  start = stop = 0;
  if (pixels == 0 || !(largest > 0)) return;
  auto mid = lum.begin() + std::ptrdiff_t(pixels / 2);
  std::nth_element(lum.begin(), mid, lum.end());
  double median = *mid;
  if (!(median > 0)) {
    // More than half the image is black: the median of the lit pixels instead (the paper's
    // log2(x / median) would be infinite).
    auto lit = std::partition(lum.begin(), lum.end(), [](float v) { return !(v > 0.0f); });
    auto litMid = lit + (lum.end() - lit) / 2;
    std::nth_element(lit, litMid, lum.end());
    median = *litMid;
  }
  const ToneCurve curve = toneCurve(toneMapper);
  const double x = toneCurveInverse(curve, kToneMapTarget);
  start = std::log2(x / largest);
  stop = std::log2(x / median);
}

FlipResult hdrFlip(const float* const referenceLinear[3], const float* const testLinear[3],
                   int width, int height, const FlipOptions& options) {
  FlipResult r;
  r.hdr = true;
  r.width = width;
  r.height = height;
  const size_t n = size_t(width) * size_t(height);
  r.errors.assign(n, 0.0f);
  if (n == 0) return r;

  double start = options.startExposure, stop = options.stopExposure;
  if (std::isnan(start) || std::isnan(stop)) {
    double s0, s1;
    flipExposureRange(referenceLinear, n, options.toneMapper, s0, s1);
    if (std::isnan(start)) start = s0;
    if (std::isnan(stop)) stop = s1;
  }
  if (stop < start) std::swap(start, stop);
  const int exposures =
      options.exposures > 0 ? options.exposures : std::max(2, int(std::ceil(stop - start)));
  const double step = exposures > 1 ? (stop - start) / double(exposures - 1) : 0.0;
  r.startExposure = start;
  r.stopExposure = stop;
  r.exposures = exposures;

  const ToneCurve curve = toneCurve(options.toneMapper);
  FlipWorkspace ws(width, height, options.pixelsPerDegree);
  Plane mapped[3], errors(n);
  for (Plane& p : mapped) p.resize(n);
  const float* planes[3] = {mapped[0].data(), mapped[1].data(), mapped[2].data()};
  const double* k = curve.k;
  for (int e = 0; e < exposures; ++e) {
    const double scale = std::exp2(start + double(e) * step);
    for (int which = 0; which < 2; ++which) {
      const float* const* in = which == 0 ? referenceLinear : testLinear;
      forRows(height, [&](int y) {
        for (size_t i = size_t(y) * size_t(width), end = i + size_t(width); i < end; ++i) {
          double rgb[3];
          for (int c = 0; c < 3; ++c) rgb[c] = scale * hdrInput(in[c][i]);
          const double lum = luminance(rgb[0], rgb[1], rgb[2]);
          for (int c = 0; c < 3; ++c) {
            const double x = rgb[c];
            double v;
            if (curve.reinhard) {
              v = x / (1.0 + lum);
            } else {
              const double den = k[3] * x * x + k[4] * x + k[5];
              v = std::isinf(den) ? 1.0 : (k[0] * x * x + k[1] * x + k[2]) / den;
            }
            mapped[c][i] = float(std::clamp(v, 0.0, 1.0));
          }
        }
      });
      ws.prepare(planes, which);
    }
    ws.combine(errors.data());
    for (size_t i = 0; i < n; ++i) r.errors[i] = std::max(r.errors[i], errors[i]);
  }
  summarize(r);
  return r;
}

std::string computeFlip(const ChannelImage& reference, const ChannelImage& test,
                        const FlipOptions& options, FlipResult& out) {
  if (reference.width != test.width || reference.height != test.height)
    return "images differ in size";
  const float* ref[3];
  const float* tst[3];
  for (int c = 0; c < 3; ++c) {
    const std::string name(1, "RGB"[c]);
    const int a = reference.find(name), b = test.find(name);
    if (a < 0 || b < 0) return "ꟻLIP needs R, G and B channels in both images";
    ref[c] = reference.plane(a);
    tst[c] = test.plane(b);
  }
  out = reference.displayReferred ? ldrFlip(ref, tst, reference.width, reference.height, options)
                                  : hdrFlip(ref, tst, reference.width, reference.height, options);
  return {};
}

ImageRGBA flipErrorMap(const FlipResult& result) {
  ImageRGBA map(result.width, result.height);
  for (size_t i = 0; i < result.errors.size(); ++i) {
    const float* c = magmaColor(result.errors[i]);
    float* p = &map.pixels[i * 4];
    p[0] = c[0], p[1] = c[1], p[2] = c[2], p[3] = 1.0f;
  }
  return map;
}

}  // namespace illum
