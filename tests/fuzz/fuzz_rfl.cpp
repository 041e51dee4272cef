// The .rfl reader (obj-mtl-spec.md §3.2), then the curve's evaluation and its XYZ/RGB.
// Property: the wavelengths it returns are strictly increasing (spectral.h).
#include <cmath>

#include "fuzz_support.h"
#include "scene/spectral.h"

namespace illum::fuzz {

int fuzzRfl(const uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  Diagnostics diagnostics;
  SpectralCurve curve = parseRflText(input, "fuzz.rfl", diagnostics);
  if (curve.wavelengths.size() != curve.values.size())
    propertyFailed("an .rfl curve has as many values as wavelengths");
  for (size_t i = 1; i < curve.wavelengths.size(); ++i)
    if (!(curve.wavelengths[i - 1] < curve.wavelengths[i]))
      propertyFailed("an .rfl curve's wavelengths are strictly increasing");
  if (!curve.empty()) {
    for (float lambda : {300.0f, 380.0f, 555.5f, 780.0f, 900.0f}) (void)curve.evaluate(lambda);
    (void)xyzToLinearRec709(spectrumToXyz(curve, 1.0f));
  }
  return 0;
}

}  // namespace illum::fuzz

ILLUM_FUZZ_TARGET(fuzzRfl)
