#include "film/image_comparison.h"

#include <algorithm>
#include <chrono>

namespace illum {
namespace {

// The images of one comparison as they were read (the second reference may be null).
struct ComparisonImages {
  const ChannelImage *reference, *secondReference, *test;
};

// Pixels where any of `planes` holds NaN or Inf; planes not of `pixels` values are skipped.
size_t nonFinitePixels(const std::vector<const std::vector<float>*>& planes, size_t pixels) {
  std::vector<char> bad(pixels, 0);
  for (const std::vector<float>* plane : planes)
    if (plane->size() == pixels)
      for (size_t i = 0; i < pixels; ++i) bad[i] |= !std::isfinite((*plane)[i]);
  return size_t(std::count(bad.begin(), bad.end(), 1));
}

// Every plane the statistical test reads, as stored in the files: the compared channels of both
// images (`ref`, `test`), the variance layers of the tested channels in the reference and the
// test, and those channels and layers of the second reference render.
std::vector<const std::vector<float>*> statisticalInputs(const ChannelImage& ref,
                                                         const ChannelImage& test,
                                                         const StatisticalReference& sref,
                                                         const ComparisonImages& files) {
  std::vector<const std::vector<float>*> planes;
  for (const auto& p : ref.planes) planes.push_back(&p);
  for (const auto& p : test.planes) planes.push_back(&p);
  const auto add = [&](const ChannelImage* image, const std::string& name) {
    if (const int c = image ? image->find(name) : -1; c >= 0)
      planes.push_back(&image->planes[size_t(c)]);
  };
  for (const auto& name : sref.channels) {
    add(files.reference, "variance." + name);
    add(files.test, "variance." + name);
    add(files.secondReference, name);
    add(files.secondReference, "variance." + name);
  }
  return planes;
}

}  // namespace

ImageComparison failedComparison(std::string name, CompareOutcome outcome, std::string error) {
  ImageComparison c;
  c.name = std::move(name);
  c.outcome = outcome;
  c.error = std::move(error);
  return c;
}

ImageComparison compareImageSet(const ChannelImage& reference, const ChannelImage* secondReference,
                                const ChannelImage& test, const ComparisonOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  ImageComparison c;
  const auto finish = [&]() -> ImageComparison& {
    c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return c;
  };

  // --channels narrows the threshold comparison and ꟻLIP; the statistical test still finds the
  // variance layers it needs in the full images.
  ChannelImage ref = reference, tst = test;
  if (!options.channels.empty()) {
    if (std::string missing = selectChannels(reference, options.channels, ref); !missing.empty()) {
      c.outcome = CompareOutcome::NotComparable;
      c.error = "the reference has no channel " + missing;
      return finish();
    }
    if (std::string missing = selectChannels(test, options.channels, tst); !missing.empty()) {
      c.outcome = CompareOutcome::NotComparable;
      c.error = "the test has no channel " + missing;
      return finish();
    }
  }

  // Alpha is a channel like any other: when only one image has A the two are not comparable,
  // whatever the formats (an RGBA EXR against an RGB PNG or EXR). Inventing an opaque A for the
  // other image passed a test that had lost its alpha, and dropping A quietly would too; a
  // golden image's channel set is part of what is tested. --channels R,G,B compares the colour
  // alone when that is what is meant.

  // In statistical mode the threshold numbers are a summary: a test without the reference's
  // variance layer is still comparable, over the channels both have.
  if (options.statistical && !options.thresholdsCount && options.channels.empty()) {
    std::vector<std::string> common;
    for (const auto& name : ref.names)
      if (tst.find(name) >= 0) common.push_back(name);
    selectChannels(reference, common, ref);
    selectChannels(test, common, tst);
  }
  c.thresholds = compareImages(ref, tst, options.thresholds);
  c.thresholdsCount = options.thresholdsCount;
  if (c.thresholds->outcome == CompareOutcome::NotComparable) {
    c.outcome = CompareOutcome::NotComparable;
    // The reason alone: the outcome says NOT COMPARABLE already (the message begins with it).
    const std::string verdict = std::string(outcomeName(c.outcome)) + ": ";
    const std::string& message = c.thresholds->message;
    c.error = message.rfind(verdict, 0) == 0 ? message.substr(verdict.size()) : message;
    return finish();
  }
  // Non-finite values fail whatever mode decides (a NaN or Inf in a render is always a bug).
  c.outcome = options.thresholdsCount || c.thresholds->nonFinitePixels > 0 ? c.thresholds->outcome
                                                                           : CompareOutcome::Pass;

  if (options.flip) {
    FlipResult flip;
    c.flipError = computeFlip(ref, tst, options.flipOptions, flip);
    if (c.flipError.empty()) {
      flip.maxX += ref.x0, flip.maxY += ref.y0;  // image coordinates, as the thresholds'
      c.flipFail = options.flipFail;
      c.flipOutcome = !std::isnan(options.flipFail) && flip.mean > options.flipFail
                          ? CompareOutcome::Fail
                          : CompareOutcome::Pass;
      c.flip = std::move(flip);
      c.outcome = worse(c.outcome, c.flipOutcome);
    } else if (!std::isnan(options.flipFail)) {
      c.outcome = worse(c.outcome, CompareOutcome::NotComparable);
      c.error = "ꟻLIP: " + c.flipError;
    }
  }

  if (options.statistical) {
    StatisticalReference sref;
    std::string err;
    if (secondReference && !sameDataWindow(reference, *secondReference) &&
        reference.width == secondReference->width && reference.height == secondReference->height)
      err = "the two reference renders differ in data window (" + dataWindowText(reference) +
            " vs " + dataWindowText(*secondReference) + ")";
    else
      err = secondReference ? statisticalReferenceFromPair(reference, *secondReference, sref)
                            : statisticalReferenceFromVariance(reference, sref);
    if (err.empty() && !options.channels.empty()) {
      StatisticalReference narrowed = sref;
      narrowed.channels.clear(), narrowed.mean.clear(), narrowed.variance.clear();
      narrowed.singleRenderVariance.clear();
      for (size_t k = 0; k < sref.channels.size(); ++k) {
        if (std::find(options.channels.begin(), options.channels.end(), sref.channels[k]) ==
            options.channels.end())
          continue;
        narrowed.channels.push_back(sref.channels[k]);
        narrowed.mean.push_back(sref.mean[k]);
        narrowed.variance.push_back(sref.variance[k]);
        narrowed.singleRenderVariance.push_back(sref.singleRenderVariance[k]);
      }
      if (narrowed.channels.empty()) err = "none of the --channels has a variance to test against";
      sref = std::move(narrowed);
    }
    if (!err.empty()) {
      c.outcome = worse(c.outcome, CompareOutcome::NotComparable);
      c.error = "statistical test: " + err;
      return finish();
    }
    // A NaN/Inf the thresholds did not see (in a variance layer or the second reference) fails
    // as one in the compared channels does; the Welch test alone would let a few through.
    addNonFinitePixels(
        *c.thresholds,
        nonFinitePixels(statisticalInputs(ref, tst, sref, {&reference, secondReference, &test}),
                        ref.pixels()),
        options.thresholds);
    if (c.thresholds->nonFinitePixels > 0) c.outcome = worse(c.outcome, CompareOutcome::Fail);
    StatisticalResult s = statisticalCompare(sref, test, options.statisticalOptions);
    for (StatisticalScale& scale : s.scales)  // image coordinates, as the thresholds'
      scale.worstX += ref.x0, scale.worstY += ref.y0;
    c.outcome = worse(c.outcome, s.outcome);
    if (s.outcome == CompareOutcome::NotComparable) c.error = "statistical test: " + s.message;
    c.statistical = std::move(s);
    c.statisticalReference = std::move(sref);
  }
  return finish();
}

}  // namespace illum
