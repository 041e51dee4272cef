// What `illum test` prints and writes besides the HTML pages: a line per finished case, the
// summary table, each case's details, and JUnit XML with one testcase per case.
#pragma once

#include <string>
#include <string_view>

#include "app/golden_suite.h"
#include "core/markup.h"

namespace illum {

// "[3/11] cornell-box  PASS  0.42 s" (and the first reason when it did not pass).
std::string goldenCaseLine(const GoldenCaseResult& r, size_t done, size_t total);

// The verdict word of a case: PASS, WARNING, FAILURE, ERROR (could not run), UPDATED.
std::string goldenVerdictName(const GoldenCaseResult& r);

// Every reason, the regions that failed, then `illum compare`'s text report of the case.
std::string goldenCaseText(const GoldenCaseResult& r);

// One row per case (mode, verdict, max error, failing pixels, worst region change, ꟻLIP mean,
// render time), the counts, and the reasons of every case that did not pass.
std::string goldenSummaryTable(const GoldenSuiteResult& suite);

// <testsuite name="illum.test">: a <testcase classname="illum.test" name=NAME> per case, with a
// <failure> for a failing case and an <error> for one that could not run.
std::string goldenJunit(const GoldenSuiteResult& suite);

}  // namespace illum
