// Image comparison with idiff's thresholds and exit-code meaning (ux-conventions.md §2):
// a pixel "fails" when any channel differs by more than failThreshold; the comparison fails when
// more than failPercent % of pixels fail, or any pixel differs by more than hardFail.
#pragma once

#include <limits>
#include <string>

#include "film/image.h"

namespace illum {

struct CompareThresholds {
  double fail = 1e-6;        // --fail
  double failPercent = 0.0;  // --failpercent
  double hardFail = std::numeric_limits<double>::infinity();  // --hardfail
  double warn = 1e-6;        // --warn
  double warnPercent = 0.0;  // --warnpercent
};

enum class CompareOutcome { Pass = 0, Warn = 1, Fail = 2, NotComparable = 3 };

struct CompareResult {
  CompareOutcome outcome = CompareOutcome::Pass;
  double meanError = 0, rmsError = 0, psnr = 0, maxError = 0;
  int maxX = 0, maxY = 0, maxChannel = 0;
  size_t failedPixels = 0, warnedPixels = 0, totalPixels = 0;
  std::string message;  // human-readable summary
};

CompareResult compareImages(const ImageRGBA& reference, const ImageRGBA& test,
                            const CompareThresholds& thresholds);

// Absolute difference image (for --diff), same size as the inputs.
ImageRGBA differenceImage(const ImageRGBA& a, const ImageRGBA& b);

}  // namespace illum
