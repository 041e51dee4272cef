// `illum test --report DIR`: one self-contained HTML page per case (DIR/NAME.html: reference,
// test, difference and ꟻLIP map tone-mapped side by side, a flip view and a slider view, the
// numbers and the verdict) and DIR/index.html linking them. Images are embedded as data: URIs
// (PNG through the imaging module), and the pages name no other file or URL, so a page works
// alone, offline, attached to a CI run.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "app/golden_suite.h"

namespace illum {

// The page of one case (its images must have been kept: GoldenSuiteOptions::keepImages).
// "" on success, else why the page could not be made.
std::string goldenCasePage(const GoldenCaseResult& r, std::string& html);

// DIR/index.html covering the suite, linking each case's page.
std::string goldenIndexPage(const GoldenSuiteResult& suite);

// The file names of the cases' pages in DIR, in the suite's order: "NAME.html" with characters
// other than letters, digits, '.', '-' and '_' replaced by '_', made unique (case-insensitively,
// for file systems that fold case) by "-2", "-3", ..., and never "index.html" (the index's).
std::vector<std::string> goldenPageNames(const GoldenSuiteResult& suite);

// Writes every case page and the index into `dir` (created). "" or the first error.
std::string writeHtmlReport(const std::filesystem::path& dir, const GoldenSuiteResult& suite);

}  // namespace illum
