// Chi-square goodness-of-fit of a direction sampler against its pdf, in the style of the tests
// pbrt and Mitsuba run: bin sampled directions over (cos theta, phi), integrate the pdf over each
// bin numerically, pool sparse bins, and compute the p-value of the statistic.
#pragma once

#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "core/math.h"

namespace illum::testing {

// Regularised upper incomplete gamma Q(a, x) by series / continued fraction.
inline double gammaQ(double a, double x) {
  if (x <= 0) return 1;
  const double lg = std::lgamma(a);
  if (x < a + 1) {
    double sum = 1 / a, term = sum;
    for (int n = 1; n < 10000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::fabs(term) < std::fabs(sum) * 1e-15) break;
    }
    return 1 - sum * std::exp(-x + a * std::log(x) - lg);
  }
  // Lentz's continued fraction for Q.
  double b = x + 1 - a, c = 1e300, d = 1 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::fabs(d) < 1e-300) d = 1e-300;
    c = b + an / c;
    if (std::fabs(c) < 1e-300) c = 1e-300;
    d = 1 / d;
    double del = d * c;
    h *= del;
    if (std::fabs(del - 1) < 1e-15) break;
  }
  return std::exp(-x + a * std::log(x) - lg) * h;
}

struct Chi2Result {
  double pValue = 0;
  double statistic = 0;
  int dof = 0;
  double sampledFraction = 0;  // fraction of sample() calls that produced a direction
  double integratedPdf = 0;    // integral of pdf over the sphere (should equal it)
};

// sample(u1, u2, &wi) -> bool; pdf(wi) -> float. Directions are local (+Z up, full sphere).
inline Chi2Result chi2Test(const std::function<bool(Vec2f, Vec3f*)>& sample,
                           const std::function<float(const Vec3f&)>& pdf, int samples = 200000,
                           int thetaBins = 10, int phiBins = 20, uint32_t seed = 1) {
  const int bins = thetaBins * phiBins;
  std::vector<double> observed(size_t(bins), 0.0), expected(size_t(bins), 0.0);
  auto binOf = [&](const Vec3f& w) {
    float cosTheta = std::clamp(w.z, -1.0f, 1.0f);
    int ti = std::min(int((cosTheta + 1) * 0.5f * thetaBins), thetaBins - 1);
    float phi = std::atan2(w.y, w.x);
    if (phi < 0) phi += 2 * kPi;
    int pi = std::min(int(phi / (2 * kPi) * phiBins), phiBins - 1);
    return ti * phiBins + pi;
  };
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> U(0.0f, 0x1.fffffep-1f);
  int produced = 0;
  for (int i = 0; i < samples; ++i) {
    Vec3f w;
    if (!sample({U(rng), U(rng)}, &w)) continue;
    ++produced;
    observed[size_t(binOf(w))] += 1;
  }
  // Integrate the pdf over each bin with a fine midpoint rule in (cos theta, phi), which is
  // area-preserving on the sphere.
  const int sub = 24;
  double total = 0;
  for (int ti = 0; ti < thetaBins; ++ti)
    for (int pi = 0; pi < phiBins; ++pi) {
      double acc = 0;
      for (int a = 0; a < sub; ++a)
        for (int b = 0; b < sub; ++b) {
          double ct = -1 + 2.0 * (ti + (a + 0.5) / sub) / thetaBins;
          double phi = 2 * kPi * (pi + (b + 0.5) / sub) / phiBins;
          double st = std::sqrt(std::max(0.0, 1 - ct * ct));
          acc += pdf(Vec3f(float(st * std::cos(phi)), float(st * std::sin(phi)), float(ct)));
        }
      double cellArea = (2.0 / thetaBins) * (2 * kPi / phiBins);
      double integral = acc / (sub * sub) * cellArea;
      expected[size_t(ti * phiBins + pi)] = integral * samples;
      total += integral;
    }
  Chi2Result r;
  r.sampledFraction = double(produced) / samples;
  r.integratedPdf = total;
  // Pool cells with expected count below 5 into one.
  double pooledObs = 0, pooledExp = 0, chi2 = 0;
  int cells = 0;
  for (int i = 0; i < bins; ++i) {
    if (expected[size_t(i)] < 5) {
      pooledObs += observed[size_t(i)];
      pooledExp += expected[size_t(i)];
      continue;
    }
    double d = observed[size_t(i)] - expected[size_t(i)];
    chi2 += d * d / expected[size_t(i)];
    ++cells;
  }
  if (pooledExp >= 5) {
    double d = pooledObs - pooledExp;
    chi2 += d * d / pooledExp;
    ++cells;
  } else if (pooledObs > 20) {
    // Samples where the pdf says there should be (almost) none: a real mismatch.
    chi2 += 1e9;
  }
  r.statistic = chi2;
  r.dof = std::max(cells - 1, 1);
  r.pValue = gammaQ(0.5 * r.dof, 0.5 * chi2);
  return r;
}

}  // namespace illum::testing
