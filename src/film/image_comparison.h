// One comparison of a test image against its reference, with every mode `illum compare` has:
// idiff's thresholds (film/compare.h), ꟻLIP (film/flip.h) and the statistical test
// (film/statistical_test.h), combined into one verdict. No file I/O: callers load the images
// (app/compare_files.h for files and folders) and format the result (film/comparison_report.h).
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "film/channel_image.h"
#include "film/compare.h"
#include "film/flip.h"
#include "film/statistical_test.h"

namespace illum {

struct ComparisonOptions {
  CompareThresholds thresholds;
  // Whether the threshold verdict counts. Off by default in statistical mode, where noise
  // differences are expected (any threshold given explicitly turns it back on).
  bool thresholdsCount = true;
  std::vector<std::string> channels;  // --channels: compare only these (empty: every channel)

  bool flip = false;  // compute ꟻLIP (on R, G, B)
  FlipOptions flipOptions;
  double flipFail = NAN;  // --flip-fail: Fail when the mean exceeds it (NaN: never)

  bool statistical = false;
  StatisticalOptions statisticalOptions;
};

struct ImageComparison {
  std::string name;  // the case: the relative file name in folder mode, else the test file
  std::string referencePath, testPath, secondReferencePath;
  CompareOutcome outcome = CompareOutcome::Pass;
  std::string error;  // why the images could not be read or compared
  double seconds = 0;

  std::optional<CompareResult> thresholds;  // always computed when comparable
  bool thresholdsCount = true;
  std::optional<FlipResult> flip;
  CompareOutcome flipOutcome = CompareOutcome::Pass;
  double flipFail = NAN;
  std::string flipError;  // why ꟻLIP could not be computed (e.g. no RGB)
  std::optional<StatisticalResult> statistical;
  std::optional<StatisticalReference> statisticalReference;  // kept for the failure image
};

// Compares `test` against `reference` (and, in statistical mode, the optional second reference
// render `secondReference`). The images' own paths are not looked at.
ImageComparison compareImageSet(const ChannelImage& reference, const ChannelImage* secondReference,
                                const ChannelImage& test, const ComparisonOptions& options);

// A case that could not be compared: Unreadable or NotComparable with the reason.
ImageComparison failedComparison(std::string name, CompareOutcome outcome, std::string error);

}  // namespace illum
