// One parameter direction of a free-form curve or surface (obj-mtl-spec.md §1.6, §1.11): its
// basis functions and where a global parameter falls. Every polynomial type (bezier, cardinal,
// taylor, bmatrix) is a basis matrix with a step (§1.11.5); bspline is evaluated with the
// Cox-de Boor recursion on its knot vector (§1.11.3).
#pragma once

#include <string>
#include <vector>

namespace illum::freeform {

enum class CurveType { BMatrix, Bezier, BSpline, Cardinal, Taylor };

// Degrees above this are refused (§1.6: "maximum degree for every type: 20").
inline constexpr int kMaxDegree = 20;

struct Basis {
  CurveType type = CurveType::Bezier;
  int degree = 0;
  int step = 0;                // segments advance by this many control points (polynomial types)
  std::vector<double> matrix;  // (degree+1)^2: row i = basis function i, column j = t^j
  std::vector<double> parms;   // global breakpoints (polynomial types) or the knot vector

  // Fills `matrix` and `step` from the type (bmatrix keeps the `bmat`/`step` values given).
  void setStandardMatrix();
  // How many control points this direction has (0 when the parms cannot describe any).
  int controlPoints() const;
  // The parameter interval the basis is defined on: [first, last breakpoint], or the
  // B-spline's evaluation window [x_n, x_{K+1}].
  double domainBegin() const;
  double domainEnd() const;
  // The segment boundaries (breakpoints or distinct knots) strictly inside (a, b).
  std::vector<double> breaksWithin(double a, double b) const;
  // "" when the parms and degree describe a valid basis whose domain holds [a, b]; else why not.
  std::string check(double a, double b) const;

  // At global parameter tau (inside the domain): the index of the first control point that
  // counts, and the degree + 1 basis values there and their derivatives by tau.
  int evaluate(double tau, double* N, double* dN) const;
};

// The name cstype gives each type ("bezier", ...).
const char* typeName(CurveType t);

}  // namespace illum::freeform
