// Spectral curve files (.rfl) and the XYZ -> working RGB conversion (obj-mtl-spec.md §3).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/diagnostics.h"
#include "core/math.h"

namespace illum {

struct SpectralCurve {
  std::vector<float> wavelengths;  // nm, strictly increasing
  std::vector<float> values;
  // `n`/`k` lines (§3.2): kept as metadata, not used.
  std::vector<std::pair<std::string, float>> metadata;

  bool empty() const { return wavelengths.empty(); }
  // Linear interpolation; outside the sampled range the end values are held (§3.2).
  float evaluate(float lambda) const;
};

// Parses .rfl text: `#`/`!` comment lines, blank lines, `lambda value` pairs (any order),
// `n`/`k` lines. Duplicates and negative wavelengths are rejected with a warning.
SpectralCurve parseRflText(std::string_view text, std::string_view fileName,
                           Diagnostics& diagnostics);
// Nothing when the file cannot be read. An empty curve (no samples) is no warning here: the
// MTL parser says either once, at the statement that named the file.
std::optional<SpectralCurve> parseRflFile(const std::string& path, Diagnostics& diagnostics);

// CIE 1931 2° XYZ relative to illuminant E, normalised so that R == 1 gives (1, 1, 1) (§3.3,
// Wyman-Sloan-Shirley multi-lobe fit).
Vec3f spectrumToXyz(const SpectralCurve& curve, float factor = 1.0f);

// E-relative XYZ -> linear Rec.709/D65 with the matrix of §3.4 (rows sum to 1). No clamping.
Vec3f xyzToLinearRec709(const Vec3f& xyz);

}  // namespace illum
