#include "film/compare.h"

#include <fmt/format.h>

#include <cmath>

namespace illum {
namespace {

constexpr char kChannelNames[4] = {'R', 'G', 'B', 'A'};

const char* outcomeName(CompareOutcome o) {
  switch (o) {
    case CompareOutcome::Pass:
      return "PASS";
    case CompareOutcome::Warn:
      return "WARNING";
    case CompareOutcome::Fail:
      return "FAILURE";
    case CompareOutcome::NotComparable:
      return "NOT COMPARABLE";
  }
  return "?";
}

bool wellFormed(const ImageRGBA& im) {
  return im.width >= 0 && im.height >= 0 &&
         im.pixels.size() == size_t(im.width) * size_t(im.height) * 4;
}

// |a - b| for one channel; +inf when the pair is not finite (equal infinities count as equal).
double channelDifference(float a, float b, bool& nonFinite) {
  nonFinite = false;
  if (std::isfinite(a) && std::isfinite(b)) return std::fabs(double(a) - double(b));
  if (a == b) return 0.0;
  nonFinite = true;
  return std::numeric_limits<double>::infinity();
}

}  // namespace

CompareResult compareImages(const ImageRGBA& reference, const ImageRGBA& test,
                            const CompareThresholds& t) {
  CompareResult r;
  if (!wellFormed(reference) || !wellFormed(test) || reference.width != test.width ||
      reference.height != test.height) {
    r.outcome = CompareOutcome::NotComparable;
    r.message = fmt::format("{}: images differ in size ({}x{} vs {}x{})", outcomeName(r.outcome),
                            reference.width, reference.height, test.width, test.height);
    return r;
  }

  r.totalPixels = size_t(reference.width) * size_t(reference.height);
  double sum = 0, sumSq = 0;
  size_t finiteValues = 0;
  for (int y = 0; y < reference.height; ++y) {
    for (int x = 0; x < reference.width; ++x) {
      const float* a = reference.at(x, y);
      const float* b = test.at(x, y);
      bool failed = false, warned = false;
      for (int c = 0; c < 4; ++c) {
        bool nonFinite;
        double d = channelDifference(a[c], b[c], nonFinite);
        if (!nonFinite) {
          sum += d;
          sumSq += d * d;
          ++finiteValues;
        }
        if (d > r.maxError) {  // strict: the first worst (or first non-finite) location is kept
          r.maxError = d;
          r.maxX = x, r.maxY = y, r.maxChannel = c;
          r.maxReference = a[c], r.maxTest = b[c];
        }
        failed = failed || nonFinite || d > t.fail;
        warned = warned || nonFinite || d > t.warn;
      }
      r.failedPixels += failed;
      r.warnedPixels += warned;
    }
  }

  if (finiteValues > 0) {
    r.meanError = sum / double(finiteValues);
    r.rmsError = std::sqrt(sumSq / double(finiteValues));
  } else if (r.totalPixels > 0) {
    r.meanError = r.rmsError = std::numeric_limits<double>::infinity();
  }
  r.psnr = r.rmsError > 0 ? 20.0 * std::log10(1.0 / r.rmsError)
                          : std::numeric_limits<double>::infinity();

  const double total = double(r.totalPixels > 0 ? r.totalPixels : 1);
  const double failedPct = 100.0 * double(r.failedPixels) / total;
  const double warnedPct = 100.0 * double(r.warnedPixels) / total;
  if (failedPct > t.failPercent || r.maxError > t.hardFail)
    r.outcome = CompareOutcome::Fail;
  else if (warnedPct > t.warnPercent || r.maxError > t.hardWarn)
    r.outcome = CompareOutcome::Warn;
  else
    r.outcome = CompareOutcome::Pass;

  r.message = fmt::format(
      "{}: {}x{}, mean error {:.6g}, RMS error {:.6g}, PSNR {:.2f} dB, max error {:.6g} at "
      "({}, {}) channel {} (reference {:.6g}, test {:.6g}); {} pixels ({:.3g}%) over warn {:g}, "
      "{} pixels ({:.3g}%) over fail {:g}",
      outcomeName(r.outcome), reference.width, reference.height, r.meanError, r.rmsError, r.psnr,
      r.maxError, r.maxX, r.maxY, kChannelNames[r.maxChannel], r.maxReference, r.maxTest,
      r.warnedPixels, warnedPct, t.warn, r.failedPixels, failedPct, t.fail);
  return r;
}

ImageRGBA differenceImage(const ImageRGBA& a, const ImageRGBA& b) {
  if (!wellFormed(a) || !wellFormed(b) || a.width != b.width || a.height != b.height) return {};
  ImageRGBA d(a.width, a.height);
  for (size_t i = 0; i < d.pixels.size(); ++i) {
    bool nonFinite;
    d.pixels[i] = float(channelDifference(a.pixels[i], b.pixels[i], nonFinite));
  }
  return d;
}

}  // namespace illum
