#include "app/golden_report.h"

#include <fmt/format.h>

#include "core/diagnostics.h"
#include "film/comparison_report.h"

namespace illum {
namespace {

std::string firstReason(const GoldenCaseResult& r) {
  if (!r.error.empty()) return r.error;
  return r.verdict.reasons.empty() ? std::string() : r.verdict.reasons.front();
}

std::string number(double v, const char* format = "{:.3g}") {
  return std::isfinite(v) ? fmt::format(fmt::runtime(format), v) : fmt::format("{}", v);
}

}  // namespace

std::string goldenVerdictName(const GoldenCaseResult& r) {
  if (!r.error.empty()) return "ERROR";
  if (r.updated) return r.verdict.outcome == CompareOutcome::Pass ? "UPDATED" : "UPDATED (SUSPECT)";
  return outcomeName(r.verdict.outcome);
}

std::string goldenCaseLine(const GoldenCaseResult& r, size_t done, size_t total) {
  std::string line = fmt::format("[{}/{}] {}  {}  {:.2f} s", done, total, printable(r.spec.name),
                                 goldenVerdictName(r), r.render.seconds);
  if (r.outcome() != CompareOutcome::Pass || r.updated) line += ": " + printable(firstReason(r));
  return line;
}

std::string goldenCaseText(const GoldenCaseResult& r) {
  std::string t = fmt::format("{}: {} ({} mode)\n", printable(r.spec.name), goldenVerdictName(r),
                              goldenModeName(r.spec.mode));
  if (!r.error.empty()) return t + "  " + printable(r.error) + "\n";
  for (const std::string& reason : r.verdict.reasons) t += "  " + printable(reason) + "\n";
  if (r.render.spp > 0)
    t += fmt::format("  rendered {} spp, seed {}, {} threads, {:.2f} s\n", r.render.spp,
                     r.render.seed, r.render.threads, r.render.seconds);
  if (!r.verdict.regions.empty())
    t += fmt::format("  {} material regions, largest change of a region mean {:.3f}%\n",
                     r.verdict.regions.size(), 100 * r.verdict.worstRegionChange);
  if (r.verdict.comparison.thresholds || !r.verdict.comparison.error.empty())
    t += comparisonText(r.verdict.comparison, r.spec.compare);
  return t;
}

std::string goldenSummaryTable(const GoldenSuiteResult& suite) {
  size_t width = 4;
  for (const auto& c : suite.cases) width = std::max(width, printable(c.spec.name).size());
  std::string t =
      fmt::format("{:<{}}  {:<11}  {:<9}  {:>10}  {:>9}  {:>8}  {:>7}  {:>7}\n", "case", width,
                  "mode", "verdict", "max error", "fail px", "region", "FLIP", "time");
  size_t passed = 0, warned = 0, failed = 0, errors = 0, updated = 0;
  for (const auto& c : suite.cases) {
    const ImageComparison& cmp = c.verdict.comparison;
    std::string maxError = "-", failPx = "-", region = "-", flip = "-";
    if (c.error.empty() && cmp.thresholds) {
      maxError = number(cmp.thresholds->maxError);
      failPx = fmt::format("{}", cmp.thresholds->failedPixels);
    }
    if (!c.verdict.regions.empty())
      region = fmt::format("{:.2f}%", 100 * c.verdict.worstRegionChange);
    if (cmp.flip) flip = fmt::format("{:.4f}", cmp.flip->mean);
    t += fmt::format("{:<{}}  {:<11}  {:<9}  {:>10}  {:>9}  {:>8}  {:>7}  {:>5.2f} s\n",
                     printable(c.spec.name), width, goldenModeName(c.spec.mode),
                     goldenVerdictName(c), maxError, failPx, region, flip, c.render.seconds);
    if (c.updated) ++updated;
    if (!c.error.empty())
      ++errors;
    else if (c.verdict.outcome == CompareOutcome::Pass)
      ++passed;
    else if (c.verdict.outcome == CompareOutcome::Warn)
      ++warned;
    else
      ++failed;
  }
  t += fmt::format("{} cases: {} passed, {} warned, {} failed, {} could not run",
                   suite.cases.size(), passed - std::min(passed, updated), warned, failed, errors);
  if (updated) t += fmt::format(", {} references updated", updated);
  t += fmt::format(" ({} jobs, {:.1f} s)\n", suite.jobs, suite.seconds);
  for (const auto& c : suite.cases) {
    if (c.outcome() < CompareOutcome::Fail) continue;
    t += fmt::format("{} {}:\n", goldenVerdictName(c), printable(c.spec.name));
    if (!c.error.empty()) t += "  " + printable(c.error) + "\n";
    for (const std::string& reason : c.verdict.reasons) t += "  " + printable(reason) + "\n";
  }
  return t;
}

std::string goldenJunit(const GoldenSuiteResult& suite) {
  size_t failures = 0, errors = 0;
  for (const auto& c : suite.cases) {
    failures += c.error.empty() && c.verdict.outcome >= CompareOutcome::Fail;
    errors += !c.error.empty();
  }
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += fmt::format("<testsuites tests=\"{}\" failures=\"{}\" errors=\"{}\" time=\"{:.3f}\">\n",
                   suite.cases.size(), failures, errors, suite.seconds);
  x += fmt::format(
      "  <testsuite name=\"illum.test\" tests=\"{}\" failures=\"{}\" errors=\"{}\" skipped=\"0\" "
      "time=\"{:.3f}\">\n",
      suite.cases.size(), failures, errors, suite.seconds);
  for (const auto& c : suite.cases) {
    x += fmt::format("    <testcase classname=\"illum.test\" name=\"{}\" time=\"{:.3f}\">\n",
                     markupEscape(c.spec.name), c.render.seconds);
    std::string reasons;
    if (!c.error.empty()) reasons = c.error;
    for (const std::string& r : c.verdict.reasons) reasons += (reasons.empty() ? "" : "\n") + r;
    const std::string message = markupEscape(firstReason(c));
    if (!c.error.empty())
      x += fmt::format("      <error type=\"ERROR\" message=\"{}\">{}</error>\n", message,
                       markupEscape(reasons));
    else if (c.verdict.outcome >= CompareOutcome::Fail)
      x += fmt::format("      <failure type=\"{}\" message=\"{}\">{}</failure>\n",
                       outcomeName(c.verdict.outcome), message, markupEscape(reasons));
    x += "      <system-out>" + markupEscape(goldenCaseText(c)) + "</system-out>\n";
    x += "    </testcase>\n";
  }
  x += "  </testsuite>\n</testsuites>\n";
  return x;
}

}  // namespace illum
