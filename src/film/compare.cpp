#include "film/compare.h"

#include <fmt/format.h>

#include <cmath>

#include "film/magma.h"

namespace illum {
namespace {

bool wellFormed(const ChannelImage& im) {
  if (im.width < 0 || im.height < 0 || im.planes.size() != im.names.size()) return false;
  for (const auto& p : im.planes)
    if (p.size() != im.pixels()) return false;
  return true;
}

// |a - b| for one channel; +inf when either value is NaN or infinite. Equal infinities are not
// "equal" here: a render that holds +Inf is broken however many times it is rendered, and
// inf - inf would be NaN anyway.
double channelDifference(float a, float b, bool& nonFinite) {
  nonFinite = !std::isfinite(a) || !std::isfinite(b);
  if (nonFinite) return std::numeric_limits<double>::infinity();
  return std::fabs(double(a) - double(b));
}

// idiff's symmetric relative error test: d / mean(|a|, |b|) > relative (always true at 0 when
// d > 0, so the absolute threshold alone decides).
bool overRelative(double d, float a, float b, double relative) {
  if (relative <= 0) return true;
  const double mean = 0.5 * (std::fabs(double(a)) + std::fabs(double(b)));
  return d > relative * mean;
}

// For each reference channel, the test channel of the same name; "" or why they differ.
std::string matchChannels(const ChannelImage& ref, const ChannelImage& test,
                          std::vector<int>& testIndex) {
  testIndex.assign(ref.names.size(), -1);
  std::string onlyRef, onlyTest, common;
  for (size_t c = 0; c < ref.names.size(); ++c) {
    testIndex[c] = test.find(ref.names[c]);
    if (testIndex[c] < 0)
      onlyRef += (onlyRef.empty() ? "" : ", ") + ref.names[c];
    else  // as --channels takes them
      common += (common.empty() ? "" : ",") + ref.names[c];
  }
  for (const auto& name : test.names)
    if (ref.find(name) < 0) onlyTest += (onlyTest.empty() ? "" : ", ") + name;
  if (onlyRef.empty() && onlyTest.empty()) return {};
  std::string why = "channels differ:";
  if (!onlyRef.empty()) why += " only the reference has " + onlyRef + ";";
  if (!onlyTest.empty()) why += " only the test has " + onlyTest + ";";
  why.pop_back();
  if (common.empty()) return why + " (no channel in common)";
  return why + " (--channels " + common + " compares the ones both have)";
}

// idiff's verdict from the counts; any NaN/Inf pixel fails whatever the thresholds allow.
CompareOutcome thresholdOutcome(const CompareResult& r, const CompareThresholds& t) {
  const double total = double(r.totalPixels > 0 ? r.totalPixels : 1);
  const double failedPct = 100.0 * double(r.failedPixels) / total;
  const double warnedPct = 100.0 * double(r.warnedPixels) / total;
  if (r.nonFinitePixels > 0) return CompareOutcome::Fail;
  if (t.allowFailures > 0 && r.failedPixels <= t.allowFailures) return CompareOutcome::Pass;
  if (failedPct > t.failPercent || r.maxError > t.hardFail) return CompareOutcome::Fail;
  if (warnedPct > t.warnPercent || r.maxError > t.hardWarn) return CompareOutcome::Warn;
  return CompareOutcome::Pass;
}

std::string resultMessage(const CompareResult& r, const CompareThresholds& t) {
  const double total = double(r.totalPixels > 0 ? r.totalPixels : 1);
  std::string message = fmt::format(
      "{}: {}x{}, mean error {:.6g}, RMS error {:.6g}, PSNR {:.2f} dB, max error {:.6g} at "
      "({}, {}) channel {} (reference {:.6g}, test {:.6g}); {} pixels ({:.3g}%) over warn {:g}, "
      "{} pixels ({:.3g}%) over fail {:g}",
      outcomeName(r.outcome), r.width, r.height, r.meanError, r.rmsError, r.psnr, r.maxError,
      r.maxX, r.maxY, r.maxChannelName, r.maxReference, r.maxTest, r.warnedPixels,
      100.0 * double(r.warnedPixels) / total, t.warn, r.failedPixels,
      100.0 * double(r.failedPixels) / total, t.fail);
  if (r.nonFinitePixels > 0) message += fmt::format("; {} pixels with NaN/Inf", r.nonFinitePixels);
  return message;
}

}  // namespace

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
    case CompareOutcome::Unreadable:
      return "UNREADABLE";
  }
  return "?";
}

CompareResult compareImages(const ChannelImage& reference, const ChannelImage& test,
                            const CompareThresholds& t) {
  CompareResult r;
  r.width = reference.width;
  r.height = reference.height;
  r.x0 = reference.x0, r.y0 = reference.y0;
  const bool fromOrigin = reference.x0 == 0 && reference.y0 == 0 && test.x0 == 0 && test.y0 == 0;
  if (!wellFormed(reference) || !wellFormed(test) ||
      (fromOrigin && (reference.width != test.width || reference.height != test.height))) {
    r.outcome = CompareOutcome::NotComparable;
    r.message = fmt::format("{}: images differ in size ({}x{} vs {}x{})", outcomeName(r.outcome),
                            reference.width, reference.height, test.width, test.height);
    return r;
  }
  // Pixels at different places of the image (a crop or tile of another region) are other
  // pixels, however alike their sizes: as a size mismatch, with both data windows named.
  if (!sameDataWindow(reference, test)) {
    r.outcome = CompareOutcome::NotComparable;
    r.message =
        fmt::format("{}: images differ in data window (reference {}, test {})",
                    outcomeName(r.outcome), dataWindowText(reference), dataWindowText(test));
    return r;
  }
  std::vector<int> testIndex;
  if (std::string why = matchChannels(reference, test, testIndex); !why.empty()) {
    r.outcome = CompareOutcome::NotComparable;
    r.message = fmt::format("{}: {}", outcomeName(r.outcome), why);
    return r;
  }

  const int channels = reference.channels();
  r.channelNames = reference.names;
  r.perChannel.resize(size_t(channels));
  for (int c = 0; c < channels; ++c) r.perChannel[size_t(c)].name = reference.names[size_t(c)];
  std::vector<const float*> a(static_cast<size_t>(channels)), b(static_cast<size_t>(channels));
  for (int c = 0; c < channels; ++c) {
    a[size_t(c)] = reference.plane(c);
    b[size_t(c)] = test.plane(testIndex[size_t(c)]);
  }
  std::vector<size_t> finitePerChannel(size_t(channels), 0);
  std::vector<double> sumPerChannel(size_t(channels), 0.0);

  r.maxX = reference.x0, r.maxY = reference.y0;  // image coordinates (the data window's origin)
  r.totalPixels = reference.pixels();
  double sum = 0, sumSq = 0;
  size_t finiteValues = 0;
  size_t maxIndex = 0;
  for (int y = 0; y < reference.height; ++y) {
    for (int x = 0; x < reference.width; ++x) {
      const size_t i = size_t(y) * size_t(reference.width) + size_t(x);
      bool failed = false, warned = false, pixelNonFinite = false;
      for (int c = 0; c < channels; ++c) {
        const float va = a[size_t(c)][i], vb = b[size_t(c)][i];
        bool nonFinite;
        const double d = channelDifference(va, vb, nonFinite);
        ChannelErrors& ce = r.perChannel[size_t(c)];
        if (!nonFinite) {
          sum += d;
          sumSq += d * d;
          ++finiteValues;
          sumPerChannel[size_t(c)] += d;
          ++finitePerChannel[size_t(c)];
        }
        if (d > ce.maxError) ce.maxError = d;
        if (d > r.maxError) {  // strict: the first worst (or first non-finite) location is kept
          r.maxError = d;
          r.maxX = reference.x0 + x, r.maxY = reference.y0 + y, r.maxChannel = c;
          r.maxReference = va, r.maxTest = vb;
          maxIndex = i;
        }
        pixelNonFinite = pixelNonFinite || nonFinite;
        failed = failed || nonFinite || (d > t.fail && overRelative(d, va, vb, t.failRelative));
        warned = warned || nonFinite || (d > t.warn && overRelative(d, va, vb, t.warnRelative));
      }
      r.failedPixels += failed;
      r.warnedPixels += warned;
      r.nonFinitePixels += pixelNonFinite;
    }
  }
  if (channels > 0) {
    r.maxChannelName = reference.names[size_t(r.maxChannel)];
    for (int c = 0; c < channels; ++c) {
      r.maxPixelReference.push_back(a[size_t(c)][maxIndex]);
      r.maxPixelTest.push_back(b[size_t(c)][maxIndex]);
      ChannelErrors& ce = r.perChannel[size_t(c)];
      ce.meanError = finitePerChannel[size_t(c)]
                         ? sumPerChannel[size_t(c)] / double(finitePerChannel[size_t(c)])
                         : 0.0;
    }
  }

  if (finiteValues > 0) {
    r.meanError = sum / double(finiteValues);
    r.rmsError = std::sqrt(sumSq / double(finiteValues));
  } else if (r.totalPixels > 0 && channels > 0) {
    r.meanError = r.rmsError = std::numeric_limits<double>::infinity();
  }
  r.psnr = r.rmsError > 0 ? 20.0 * std::log10(1.0 / r.rmsError)
                          : std::numeric_limits<double>::infinity();

  r.outcome = thresholdOutcome(r, t);
  r.message = resultMessage(r, t);
  return r;
}

void addNonFinitePixels(CompareResult& r, size_t pixels, const CompareThresholds& t) {
  if (pixels <= r.nonFinitePixels) return;
  r.nonFinitePixels = pixels;
  r.outcome = thresholdOutcome(r, t);
  r.message = resultMessage(r, t);
}

CompareResult compareImages(const ImageRGBA& reference, const ImageRGBA& test,
                            const CompareThresholds& thresholds) {
  const auto wellFormedRgba = [](const ImageRGBA& im) {
    return im.width >= 0 && im.height >= 0 &&
           im.pixels.size() == size_t(im.width) * size_t(im.height) * 4;
  };
  if (!wellFormedRgba(reference) || !wellFormedRgba(test) || reference.width != test.width ||
      reference.height != test.height) {
    CompareResult r;
    r.outcome = CompareOutcome::NotComparable;
    r.message = fmt::format("{}: images differ in size ({}x{} vs {}x{})", outcomeName(r.outcome),
                            reference.width, reference.height, test.width, test.height);
    return r;
  }
  return compareImages(channelImageFromRgba(reference), channelImageFromRgba(test), thresholds);
}

ChannelImage differenceImage(const ChannelImage& reference, const ChannelImage& test, bool absolute,
                             double scale) {
  std::vector<int> testIndex;
  if (!wellFormed(reference) || !wellFormed(test) || reference.width != test.width ||
      reference.height != test.height || !sameDataWindow(reference, test) ||
      !matchChannels(reference, test, testIndex).empty())
    return {};
  ChannelImage d;
  d.width = reference.width;
  d.height = reference.height;
  d.x0 = reference.x0, d.y0 = reference.y0;
  d.displayWidth = reference.displayWidth, d.displayHeight = reference.displayHeight;
  for (int c = 0; c < reference.channels(); ++c) {
    const float* a = reference.plane(c);
    const float* b = test.plane(testIndex[size_t(c)]);
    std::vector<float> plane(reference.pixels());
    for (size_t i = 0; i < plane.size(); ++i) {
      bool nonFinite;
      const double magnitude = channelDifference(a[i], b[i], nonFinite);
      const double signedDiff = nonFinite ? magnitude : double(a[i]) - double(b[i]);
      plane[i] = float((absolute ? magnitude : signedDiff) * scale);
    }
    d.addChannel(reference.names[size_t(c)], std::move(plane));
  }
  return d;
}

ImageRGBA differenceHeatMap(const ChannelImage& difference, double* topOut) {
  ImageRGBA map(difference.width, difference.height);
  std::vector<float> largest(difference.pixels(), 0.0f);
  for (int c = 0; c < difference.channels(); ++c) {
    const float* d = difference.plane(c);
    for (size_t i = 0; i < largest.size(); ++i) {
      const float m = std::isfinite(d[i]) ? std::fabs(d[i]) : INFINITY;
      largest[i] = std::max(largest[i], m);
    }
  }
  double top = 0;
  for (float m : largest)
    if (std::isfinite(m)) top = std::max(top, double(m));
  for (size_t i = 0; i < largest.size(); ++i) {
    const float value = largest[i] == 0 ? 0.0f : top > 0 ? float(largest[i] / top) : 1.0f;
    const float* rgb = magmaColor(std::min(value, 1.0f));
    float* p = &map.pixels[4 * i];
    p[0] = rgb[0], p[1] = rgb[1], p[2] = rgb[2], p[3] = 1.0f;
  }
  if (topOut) *topOut = top;
  return map;
}

ImageRGBA differenceImage(const ImageRGBA& a, const ImageRGBA& b) {
  if (a.width != b.width || a.height != b.height ||
      a.pixels.size() != size_t(a.width) * size_t(a.height) * 4 ||
      b.pixels.size() != a.pixels.size())
    return {};
  ImageRGBA d(a.width, a.height);
  for (size_t i = 0; i < d.pixels.size(); ++i) {
    bool nonFinite;
    d.pixels[i] = float(channelDifference(a.pixels[i], b.pixels[i], nonFinite));
  }
  return d;
}

}  // namespace illum
