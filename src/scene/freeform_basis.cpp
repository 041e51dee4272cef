#include "scene/freeform_basis.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace illum::freeform {

namespace {

double binomial(int n, int k) {
  double r = 1;
  for (int i = 1; i <= k; ++i) r = r * double(n - k + i) / double(i);
  return r;
}

bool polynomial(CurveType t) { return t != CurveType::BSpline; }

}  // namespace

const char* typeName(CurveType t) {
  switch (t) {
    case CurveType::BMatrix:
      return "bmatrix";
    case CurveType::Bezier:
      return "bezier";
    case CurveType::BSpline:
      return "bspline";
    case CurveType::Cardinal:
      return "cardinal";
    case CurveType::Taylor:
      return "taylor";
  }
  return "?";
}

void Basis::setStandardMatrix() {
  const int n = degree, size = n + 1;
  if (type == CurveType::Bezier) {
    // Bernstein: b_ij = C(n,i) C(n-i, j-i) (-1)^(j-i) for j >= i (§1.11.5).
    matrix.assign(size_t(size * size), 0.0);
    for (int i = 0; i <= n; ++i)
      for (int j = i; j <= n; ++j)
        matrix[size_t(i * size + j)] =
            binomial(n, i) * binomial(n - i, j - i) * ((j - i) % 2 ? -1.0 : 1.0);
    step = n;
  } else if (type == CurveType::Cardinal) {
    // Catmull-Rom (§1.11.5's table), cubic only.
    matrix = {0, -0.5, 1, -0.5, 1, 0, -2.5, 1.5, 0, 0.5, 2, -1.5, 0, 0, -0.5, 0.5};
    step = 1;
  } else if (type == CurveType::Taylor) {
    matrix.assign(size_t(size * size), 0.0);
    for (int i = 0; i <= n; ++i) matrix[size_t(i * size + i)] = 1.0;
    step = n + 1;
  }
}

int Basis::controlPoints() const {
  if (!polynomial(type)) return std::max(0, int(parms.size()) - degree - 1);
  const int segments = int(parms.size()) - 1;
  return segments < 1 ? 0 : (segments - 1) * step + degree + 1;
}

double Basis::domainBegin() const {
  if (parms.empty()) return 0;
  return polynomial(type) ? parms.front() : parms[size_t(std::min<int>(degree, parms.size() - 1))];
}

double Basis::domainEnd() const {
  if (parms.empty()) return 0;
  return polynomial(type) ? parms.back()
                          : parms[size_t(std::min<int>(controlPoints(), parms.size() - 1))];
}

std::vector<double> Basis::breaksWithin(double a, double b) const {
  std::vector<double> out;
  const double lo = std::min(a, b), hi = std::max(a, b);
  for (double x : parms)
    if (x > lo && x < hi && (out.empty() || out.back() != x)) out.push_back(x);
  return out;
}

std::string Basis::check(double a, double b) const {
  const int n = degree;
  if (n < 1 || n > kMaxDegree)
    return fmt::format("degree {} is outside 1..{} (§1.6)", n, kMaxDegree);
  for (double x : parms)
    if (!std::isfinite(x)) return "a parameter value is not finite";
  if (polynomial(type)) {
    if (type == CurveType::BMatrix && matrix.size() != size_t((n + 1) * (n + 1)))
      return fmt::format("its basis matrix has {} values; degree {} needs {} (§1.6, bmat)",
                         matrix.size(), n, (n + 1) * (n + 1));
    if (step < 1) return "its step is not given or below 1 (§1.6, step)";
    if (parms.size() < 2)
      return fmt::format("'parm' gives {} value(s); at least 2 are needed", parms.size());
    for (size_t i = 1; i < parms.size(); ++i)
      if (!(parms[i] > parms[i - 1]))
        return "its 'parm' values do not increase (§1.7: a segment of zero length cannot be "
               "evaluated)";
  } else {
    const size_t q = parms.size();
    if (q < size_t(2 * n + 2))
      return fmt::format("{} knot(s) for degree {}: at least {} are needed (§1.11.3)", q, n,
                         2 * n + 2);
    for (size_t i = 1; i < q; ++i)
      if (parms[i] < parms[i - 1]) return "its knots decrease (§1.11.3, condition 1)";
    if (!(parms[0] < parms[size_t(n + 1)]) || !(parms[q - size_t(n) - 2] < parms[q - 1]))
      return "an end knot repeats more than degree + 1 times (§1.11.3, conditions 2-3)";
    for (size_t i = 1; i + size_t(n) + 1 < q - 1; ++i)
      if (!(parms[i] < parms[i + size_t(n)]))
        return "an inner knot repeats more than degree times (§1.11.3, condition 4)";
    if (!(domainBegin() < domainEnd()))
      return "its knots leave an empty evaluation window (§1.11.3)";
  }
  const double lo = std::min(a, b), hi = std::max(a, b);
  const double slack = 1e-9 * std::max(1.0, std::abs(domainEnd() - domainBegin()));
  if (!(lo < hi)) return fmt::format("its parameter range {} to {} is empty", a, b);
  if (lo < domainBegin() - slack || hi > domainEnd() + slack)
    return fmt::format("its parameter range {} to {} leaves the basis' domain {} to {}", a, b,
                       domainBegin(), domainEnd());
  return {};
}

int Basis::evaluate(double tau, double* N, double* dN) const {
  const int n = degree;
  if (polynomial(type)) {
    const int segments = int(parms.size()) - 1;
    int k = int(std::upper_bound(parms.begin(), parms.end(), tau) - parms.begin()) - 1;
    k = std::clamp(k, 0, segments - 1);
    const double length = parms[size_t(k) + 1] - parms[size_t(k)];
    const double t = (tau - parms[size_t(k)]) / length;  // §1.11.2
    for (int m = 0; m <= n; ++m) {
      const double* row = &matrix[size_t(m * (n + 1))];
      double value = 0, slope = 0;
      for (int j = n; j >= 0; --j) {  // Horner, with the derivative alongside
        slope = slope * t + value;
        value = value * t + row[j];
      }
      N[m] = value;
      dN[m] = slope / length;
    }
    return k * step;
  }
  // B-spline: the span x_i <= tau < x_{i+1} with n <= i <= K (the last non-empty span at the
  // window's end, where the half-open intervals would leave every basis function 0).
  const std::vector<double>& x = parms;
  const int K = controlPoints() - 1;
  int i = int(std::upper_bound(x.begin(), x.end(), tau) - x.begin()) - 1;
  i = std::clamp(i, n, K);
  while (i > n && !(x[size_t(i)] < x[size_t(i) + 1])) --i;
  // Cox-de Boor on the triangle of the functions that do not vanish on the span: cur[r] is
  // N_{i-d+r, d} after step d; `lower` keeps degree n - 1 for the derivative.
  std::array<double, kMaxDegree + 2> cur{}, next{}, lower{};
  cur[0] = 1;
  auto knot = [&](int k) { return x[size_t(k)]; };
  for (int d = 1; d <= n; ++d) {
    if (d == n) lower = cur;
    for (int r = 0; r <= d; ++r) {
      const int k = i - d + r;
      double v = 0;
      if (r >= 1) {
        const double den = knot(k + d) - knot(k);
        if (den > 0) v += (tau - knot(k)) / den * cur[size_t(r) - 1];
      }
      if (r <= d - 1) {
        const double den = knot(k + d + 1) - knot(k + 1);
        if (den > 0) v += (knot(k + d + 1) - tau) / den * cur[size_t(r)];
      }
      next[size_t(r)] = v;
    }
    cur = next;
  }
  for (int r = 0; r <= n; ++r) {
    const int k = i - n + r;
    double s = 0;
    if (r >= 1) {
      const double den = knot(k + n) - knot(k);
      if (den > 0) s += lower[size_t(r) - 1] / den;
    }
    if (r <= n - 1) {
      const double den = knot(k + n + 1) - knot(k + 1);
      if (den > 0) s -= lower[size_t(r)] / den;
    }
    N[r] = cur[size_t(r)];
    dN[r] = n * s;
  }
  return i - n;
}

}  // namespace illum::freeform
