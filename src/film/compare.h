// Image comparison with idiff's thresholds and exit-code meaning (ux-conventions.md §2):
// a pixel "fails" when any channel differs by more than failThreshold; the comparison fails when
// more than failPercent % of pixels fail, or any pixel differs by more than hardFail.
#pragma once

#include <limits>
#include <string>

#include "film/image.h"

namespace illum {

struct CompareThresholds {
  double fail = 1e-6;                                         // --fail
  double failPercent = 0.0;                                   // --failpercent
  double hardFail = std::numeric_limits<double>::infinity();  // --hardfail
  double warn = 1e-6;                                         // --warn
  double warnPercent = 0.0;                                   // --warnpercent
  double hardWarn = std::numeric_limits<double>::infinity();  // --hardwarn
};

enum class CompareOutcome { Pass = 0, Warn = 1, Fail = 2, NotComparable = 3 };

struct CompareResult {
  CompareOutcome outcome = CompareOutcome::Pass;
  double meanError = 0, rmsError = 0, psnr = 0, maxError = 0;
  int maxX = 0, maxY = 0, maxChannel = 0;  // where maxError is (channel 0..3 = R, G, B, A)
  float maxReference = 0, maxTest = 0;     // the two values there
  size_t failedPixels = 0, warnedPixels = 0, totalPixels = 0;
  std::string message;  // human-readable summary
};

// Every channel of RGBA is compared (ImageRGBA always has all four; A is part of the verdict).
// Counts: a pixel is "warned" when any channel differs by more than `warn` (failing pixels are
// warned too, as in idiff) and "failed" when any differs by more than `fail`.
// Verdict: Fail if failed% > failPercent or maxError > hardFail; else Warn if warned% >
// warnPercent or maxError > hardWarn; else Pass. Different sizes -> NotComparable.
// NaN/Inf: a non-finite value in either image at a channel (unless both hold the same infinity)
// fails that pixel whatever the thresholds and makes maxError = +inf; such channels are left out
// of the mean/RMS/PSNR sums, which describe the finite differences. (Stricter than idiff, which
// lets NaN match NaN: a NaN in a render is always a bug.)
// PSNR uses a peak of 1.0 and is +inf for identical images.
CompareResult compareImages(const ImageRGBA& reference, const ImageRGBA& test,
                            const CompareThresholds& thresholds);

// Absolute difference image (for --diff), same size as the inputs, every channel |a - b| (A too,
// as idiff -abs); a non-finite difference is stored as +inf. Different sizes -> empty image.
ImageRGBA differenceImage(const ImageRGBA& a, const ImageRGBA& b);

}  // namespace illum
