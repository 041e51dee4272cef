// The magma colour map the ꟻLIP tool shows its error maps in.
#pragma once

namespace illum {

// sRGB-encoded R, G, B in [0, 1] for a value in [0, 1] (clamped; NaN is the brightest), from
// the nearest of 256 entries.
const float* magmaColor(float value);

}  // namespace illum
