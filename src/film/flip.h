// ꟻLIP, the perceptual difference of flipping between two images, implemented from the papers:
// - LDR-ꟻLIP: Andersson, Nilsson, Akenine-Möller, Oskarsson, Åström, Fairchild, "FLIP: A
//   Difference Evaluator for Alternating Images", HPG 2020 (colour pipeline §4: YCxCz, CSF
//   filters, Hunt-adjusted L*a*b*, HyAB, error redistribution; feature pipeline §5: edges and
//   points of the achromatic channel; combination §6);
// - HDR-ꟻLIP: Andersson, Nilsson, Shirley, Akenine-Möller, "Visualizing Errors in Rendered High
//   Dynamic Range Images", Eurographics 2021 (§3: tone map at exposures from the reference's
//   range, LDR-ꟻLIP per exposure, per-pixel maximum).
// With the published parameters: qc = 0.7, qf = 0.5, pc = 0.4, pt = 0.95, edge filter width
// w = 0.082 degrees, 67.02 pixels per degree (a 0.7 m wide 4K screen seen from 0.7 m), ACES
// tone mapping (Narkowicz's fit, with FLIP's 0.6 pre-exposure folded in), t = 0.85.
// The error of each pixel is in [0, 1]; 0 for identical images.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "film/channel_image.h"
#include "film/image.h"

namespace illum {

enum class FlipToneMapper { Aces, Hable, Reinhard };
const char* toneMapperName(FlipToneMapper t);
bool parseToneMapper(const std::string& name, FlipToneMapper& out);

// Pixels per degree of visual angle for a screen `screenWidthMeters` wide with
// `screenWidthPixels` columns seen from `distanceMeters` (FLIP paper §3: pixels per metre times
// the metres one degree spans at that distance, small-angle).
constexpr double pixelsPerDegree(double distanceMeters, double screenWidthMeters,
                                 double screenWidthPixels) {
  return distanceMeters * (screenWidthPixels / screenWidthMeters) * 3.14159265358979323846 / 180.0;
}
inline constexpr double kDefaultPixelsPerDegree = pixelsPerDegree(0.7, 0.7, 3840.0);

struct FlipOptions {
  double pixelsPerDegree = kDefaultPixelsPerDegree;
  // HDR only.
  FlipToneMapper toneMapper = FlipToneMapper::Aces;
  double startExposure = NAN, stopExposure = NAN;  // NaN: from the reference (HDR-ꟻLIP §3)
  int exposures = 0;                               // 0: max(2, ceil(stop - start)), one per stop
};

struct FlipResult {
  bool hdr = false;
  int width = 0, height = 0;
  std::vector<float> errors;  // per pixel, row by row, in [0, 1]
  double mean = 0, median = 0, max = 0;
  int maxX = 0, maxY = 0;
  double startExposure = 0, stopExposure = 0;  // HDR: the exposures used (stops)
  int exposures = 0;
};

// LDR-ꟻLIP of two display-referred images: R, G, B planes of sRGB-encoded values (clamped to
// [0, 1]).
FlipResult ldrFlip(const float* const referenceSrgb[3], const float* const testSrgb[3], int width,
                   int height, const FlipOptions& options = {});
// HDR-ꟻLIP of two scene-linear images (Rec.709 primaries; negative values count as 0).
FlipResult hdrFlip(const float* const referenceLinear[3], const float* const testLinear[3],
                   int width, int height, const FlipOptions& options = {});

// ꟻLIP of the R, G, B channels of two images of the same size: LDR-ꟻLIP when the reference is
// display-referred, else HDR-ꟻLIP. "" on success, else why it cannot be computed.
std::string computeFlip(const ChannelImage& reference, const ChannelImage& test,
                        const FlipOptions& options, FlipResult& out);

// The error map in the magma colour map (display-referred sRGB values in [0, 1], A = 1), as
// the ꟻLIP tool shows it.
ImageRGBA flipErrorMap(const FlipResult& result);

// The HDR exposure range HDR-ꟻLIP derives from a reference's luminance: start maps the largest
// luminance, stop the median, to the tone mapper's t = 0.85. Black references give [0, 0].
void flipExposureRange(const float* const referenceLinear[3], size_t pixels,
                       FlipToneMapper toneMapper, double& start, double& stop);

}  // namespace illum
