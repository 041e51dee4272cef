// Image comparison with idiff's thresholds and exit-code meaning (ux-conventions.md §2; the
// semantics were checked against OpenImageIO 2.4's idiff and ImageBufAlgo::compare):
// - a channel value "fails" when |a - b| > fail AND |a - b| / ((|a| + |b|) / 2) > failRelative
//   (the relative test is off at its default 0); a pixel fails when any channel fails;
// - "warns" likewise with warn and warnRelative (counted on its own: a failing pixel is also
//   warned only when it is over warn, as in idiff);
// - verdict: with allowFailures N > 0, no more than N failing pixels pass outright; otherwise
//   Fail if failed% > failPercent or the largest difference > hardFail; else Warn if warned% >
//   warnPercent or the largest difference > hardWarn; else Pass. Different sizes, data windows
//   (an EXR crop or tile elsewhere in the image) or channel sets -> NotComparable.
// (idiff 2.4 also applies allowfailures at its default 0, which makes -warn unreachable when
// nothing fails; we follow the documented meaning, where 0 turns the option off.)
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "film/channel_image.h"
#include "film/image.h"

namespace illum {

struct CompareThresholds {
  double fail = 1e-6;                                         // --fail
  double failRelative = 0.0;                                  // --failrelative
  double failPercent = 0.0;                                   // --failpercent
  double hardFail = std::numeric_limits<double>::infinity();  // --hardfail
  size_t allowFailures = 0;                                   // --allowfailures
  double warn = 1e-6;                                         // --warn
  double warnRelative = 0.0;                                  // --warnrelative
  double warnPercent = 0.0;                                   // --warnpercent
  double hardWarn = std::numeric_limits<double>::infinity();  // --hardwarn
};

// Ordered by severity: a combined verdict is the largest.
enum class CompareOutcome { Pass = 0, Warn = 1, Fail = 2, NotComparable = 3, Unreadable = 4 };
const char* outcomeName(CompareOutcome outcome);  // "PASS", "WARNING", "FAILURE", ...
inline CompareOutcome worse(CompareOutcome a, CompareOutcome b) { return a > b ? a : b; }

struct ChannelErrors {
  std::string name;
  double meanError = 0, maxError = 0;
};

struct CompareResult {
  CompareOutcome outcome = CompareOutcome::Pass;
  int width = 0, height = 0;
  int x0 = 0, y0 = 0;  // the data window's origin: where the compared pixels lie in the image
  double meanError = 0, rmsError = 0, psnr = 0, maxError = 0;
  // Where maxError is: image coordinates (the data window's origin added), channel index into
  // channelNames.
  int maxX = 0, maxY = 0, maxChannel = 0;
  float maxReference = 0, maxTest = 0;  // the two values there
  std::string maxChannelName;
  // Every channel of the pixel where maxError is, in each image (idiff's "values are ... vs").
  std::vector<float> maxPixelReference, maxPixelTest;
  std::vector<std::string> channelNames;
  std::vector<ChannelErrors> perChannel;
  size_t failedPixels = 0, warnedPixels = 0, totalPixels = 0;
  size_t nonFinitePixels = 0;  // pixels where some channel is NaN/Inf in either image
  std::string message;         // human-readable summary
};

// Compares the channels both images have under the same names, in the reference's order.
// Different sizes, data windows or channel sets -> NotComparable (message says which).
// Coordinates (maxX, maxY, the message) are the image's: the data window's origin added.
// NaN/Inf: a non-finite value in either image at a channel (even the same infinity in both)
// fails that pixel whatever the thresholds, makes maxError = +inf and the verdict Fail (even
// with allowFailures or an infinite hardFail); such channels are left out of the mean/RMS/PSNR
// sums, which describe the finite differences. (Stricter than idiff, which lets NaN match NaN:
// a NaN or Inf in a render is always a bug.)
// PSNR uses a peak of 1.0 and is +inf for identical images. mean/RMS are over all channel
// values, as idiff's.
CompareResult compareImages(const ChannelImage& reference, const ChannelImage& test,
                            const CompareThresholds& thresholds);
// Raises `result`'s NaN/Inf pixel count to `pixels` when that is more, which fails it (message
// included): for the NaN/Inf the caller found in inputs this comparison did not see, such as the
// variance layers the statistical test reads.
void addNonFinitePixels(CompareResult& result, size_t pixels, const CompareThresholds& thresholds);
// RGBA: all four channels compared (A is part of the verdict).
CompareResult compareImages(const ImageRGBA& reference, const ImageRGBA& test,
                            const CompareThresholds& thresholds);

// The --diff image: per channel (reference - test) * scale, or |reference - test| * scale with
// `absolute` (idiff -o with -abs and -scale); a pair holding NaN or Inf is stored as +inf.
// Different sizes or channels -> empty image.
ChannelImage differenceImage(const ChannelImage& reference, const ChannelImage& test, bool absolute,
                             double scale = 1.0);
// A heat map of a difference image (differenceImage above) for a PNG or JPEG: each pixel's
// largest channel magnitude through the magma colour map (sRGB-encoded), black for 0 and the
// top of the map at the image's largest finite magnitude; non-finite differences are the top.
// `*top` receives that largest magnitude (0 for identical images, which are all black).
ImageRGBA differenceHeatMap(const ChannelImage& difference, double* top = nullptr);
// RGBA absolute difference, every channel |a - b| (A too, as idiff -abs).
ImageRGBA differenceImage(const ImageRGBA& a, const ImageRGBA& b);

}  // namespace illum
