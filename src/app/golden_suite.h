// `illum test`'s engine, also what tests/golden runs: renders each golden case (app/golden_case.h)
// in-process, compares it with its reference through compare_files.h / image_comparison.h,
// adds the checks a pinned render allows (per-material region means, no NaN/Inf samples, no
// warning the reference did not have), and with `update` renders the references instead.
#pragma once

#include <cstdint>
#include <functional>
#include <regex>
#include <string>
#include <vector>

#include "app/golden_case.h"
#include "film/channel_image.h"
#include "film/image_comparison.h"

namespace illum {

// One render of a case.
struct CaseRender {
  ChannelImage image;                 // RGBA and the AOV channels asked for
  std::vector<std::string> warnings;  // load and render warnings, file paths relative to the scene
  uint64_t invalidSamples = 0;        // NaN/Inf samples dropped
  int spp = 0;                        // samples per pixel actually taken (the film's maximum)
  uint32_t seed = 0;
  int threads = 0;
  double seconds = 0;
  std::vector<std::string> materialNames;  // materialid m + 1 is materialNames[m]
  std::string error;                       // why it could not be rendered
};

// Renders `scene` with `overrides` (then render.threads = threads when > 0) and the AOVs of
// `aovMask`, reading only inside the scene's folders as `illum render` does.
CaseRender renderGoldenScene(const std::filesystem::path& scene,
                             const std::vector<std::string>& overrides, uint32_t aovMask,
                             int threads);

struct RegionCheck {
  std::string material;  // "(background)" for pixels that hit nothing
  size_t pixels = 0;
  double reference[3] = {0, 0, 0}, test[3] = {0, 0, 0};  // mean R, G, B
  double relativeChange = 0;  // the largest |test - reference| / reference over R, G, B
  bool failed = false;
};

struct GoldenVerdict {
  CompareOutcome outcome = CompareOutcome::Pass;
  ImageComparison comparison;
  std::vector<RegionCheck> regions;
  double worstRegionChange = 0;
  std::vector<std::string> newWarnings;
  uint64_t invalidSamples = 0;
  std::vector<std::string> reasons;  // one line per reason the case failed or warned
};

// The verdict on `test` against `reference` under the case's note: compareImageSet() over the
// reference's R, G, B, A (the statistical mode also finds the variance layers), then, in
// threshold mode, every material region's mean (regions from the test's materialid channel),
// and Fail for any NaN/Inf sample or warning not in the note.
GoldenVerdict judgeGoldenCase(const GoldenCase& c, const ChannelImage& reference,
                              const CaseRender& test);

struct GoldenCaseResult {
  GoldenCase spec;
  GoldenVerdict verdict;
  CaseRender render;
  ChannelImage reference;  // as read (kept for the report)
  bool updated = false;    // --update wrote the reference
  std::string error;       // could not run: the case's own error, a render or read failure
  CompareOutcome outcome() const {
    return error.empty() ? verdict.outcome : CompareOutcome::Unreadable;
  }
};

struct GoldenSuiteOptions {
  GoldenLayout layout;
  std::string filter;  // ECMAScript regex searched in the case name (empty: every case)
  bool update = false;
  int jobs = 1;             // cases rendered side by side
  int threads = 0;          // all of them (0: every core), shared between the jobs
  bool keepImages = false;  // keep reference and render in the results (for the reports)
  // Called as each case finishes (from the worker threads, one at a time).
  std::function<void(const GoldenCaseResult&, size_t done, size_t total)> onCase;
};

struct GoldenSuiteResult {
  std::vector<GoldenCaseResult> cases;  // sorted by name
  double seconds = 0;
  int jobs = 1;
  std::string error;    // a bad --filter
  bool passed() const;  // no case failed or could not run (warnings pass)
};

GoldenSuiteResult runGoldenSuite(const GoldenSuiteOptions& options);

// Runs one case: renders it and judges it against its reference, or with `update` renders the
// reference (at the note's overrides plus reference_overrides), writes it with its metadata and
// creates or updates the note.
GoldenCaseResult runGoldenCase(const GoldenCase& c, bool update, int threads, bool keepImages);

// The --set list of a case's test render: the note's overrides, then in threshold mode the
// reference's own seed and spp (GoldenCase::referenceSeed, referenceSpp).
std::vector<std::string> goldenTestSets(const GoldenCase& c);

// The equivalent `illum render` command of a case's reference, relative to the note's folder.
std::string goldenRenderCommand(const GoldenCase& c, const std::vector<std::string>& sets);

}  // namespace illum
