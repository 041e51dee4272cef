#include "film/significance.h"

#include <cmath>
#include <limits>

namespace illum {
namespace {

// Continued fraction of I_x(a, b) (modified Lentz), convergent for x < (a + 1) / (a + b + 2).
double betaContinuedFraction(double a, double b, double x) {
  constexpr double tiny = 1e-300, eps = 1e-15;
  double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::fabs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 500; ++m) {
    const double m2 = 2.0 * m;
    // Even step.
    double num = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
    d = 1.0 + num * d;
    c = 1.0 + num / c;
    if (std::fabs(d) < tiny) d = tiny;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    h *= d * c;
    // Odd step.
    num = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
    d = 1.0 + num * d;
    c = 1.0 + num / c;
    if (std::fabs(d) < tiny) d = tiny;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1.0) < eps) break;
  }
  return h;
}

}  // namespace

double regularizedIncompleteBeta(double a, double b, double x) {
  if (x <= 0) return 0.0;
  if (x >= 1) return 1.0;
  const double logFront =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  const double front = std::exp(logFront);
  if (x < (a + 1.0) / (a + b + 2.0)) return front * betaContinuedFraction(a, b, x) / a;
  return 1.0 - front * betaContinuedFraction(b, a, 1.0 - x) / b;
}

double twoSidedPValue(double t, double dof) {
  if (std::isnan(t)) return 0.0;
  const double at = std::fabs(t);
  if (std::isinf(at)) return 0.0;
  if (!(dof < 1e7)) return std::erfc(at / std::sqrt(2.0));
  // P(|T| > t) = I_{dof / (dof + t^2)}(dof / 2, 1 / 2).
  return regularizedIncompleteBeta(0.5 * dof, 0.5, dof / (dof + at * at));
}

double sidakAlpha(double alpha, size_t tests) {
  if (tests <= 1) return alpha;
  // -expm1(log1p(-alpha) / n) keeps precision for small alpha / n.
  return -std::expm1(std::log1p(-alpha) / double(tests));
}

}  // namespace illum
