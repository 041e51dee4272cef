// What `illum compare` prints and writes for scripts: the idiff-style text report, JSON with the
// numbers, and JUnit XML (one testcase per compared file).
#pragma once

#include <string>
#include <vector>

#include "film/image_comparison.h"

namespace illum {

// The human-readable report of one case, idiff's lines first ("Comparing ...", mean, RMS, PSNR,
// max error with its pixel, channel and both pixels' values, the counts over the warn and fail
// thresholds), then ꟻLIP and the statistical test, then the verdict. `withError` false leaves
// out the case's error line, for a caller that prints the error on its own (illum compare, on
// stderr).
std::string comparisonText(const ImageComparison& c, const ComparisonOptions& options,
                           bool withError = true);

// {"version": 1, "outcome": ..., "exit_code": ..., "cases": [...]}: every number of every case.
// Non-finite numbers are written as the strings "inf", "-inf" and "nan" (JSON has none).
std::string comparisonJson(const std::vector<ImageComparison>& cases,
                           const ComparisonOptions& options);

// JUnit XML: one <testsuite> named `suite`, one <testcase> per case (classname "illum.compare",
// name = the case), a <failure> for FAILURE, an <error> for NOT COMPARABLE and UNREADABLE; a
// WARNING passes and says so in <system-out>, which holds the text report.
std::string comparisonJunit(const std::vector<ImageComparison>& cases,
                            const ComparisonOptions& options, const std::string& suite);

// The worst outcome of all cases (Pass for none).
CompareOutcome overallOutcome(const std::vector<ImageComparison>& cases);

}  // namespace illum
