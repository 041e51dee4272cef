// p-values for the statistical comparison (film/statistical_test.h).
#pragma once

#include <cstddef>

namespace illum {

// Two-sided p-value of a statistic t under Student's t distribution with `dof` degrees of
// freedom (dof = +inf, or above 1e7: the standard normal). NaN t -> 0.
double twoSidedPValue(double t, double dof);

// Šidák's per-test significance that keeps the family-wise error rate at `alpha` over `tests`
// independent tests: 1 - (1 - alpha)^(1 / tests).
double sidakAlpha(double alpha, size_t tests);

// The regularised incomplete beta function I_x(a, b), x in [0, 1].
double regularizedIncompleteBeta(double a, double b, double x);

}  // namespace illum
