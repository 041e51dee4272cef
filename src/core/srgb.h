// The sRGB transfer function (IEC 61966-2-1), for the few places that decode or encode it
// without OpenColorIO: vertex colours, 8-bit environment images, ꟻLIP's input, tests. In float
// or double; the constants are the same numbers either way.
#pragma once

#include <cmath>

namespace illum {

// Encoded [0, 1] -> linear.
template <class T>
inline T srgbToLinear(T v) {
  return v <= T(0.04045) ? v / T(12.92) : std::pow((v + T(0.055)) / T(1.055), T(2.4));
}

// Linear -> encoded.
template <class T>
inline T linearToSrgb(T v) {
  return v <= T(0.0031308) ? v * T(12.92) : T(1.055) * std::pow(v, T(1) / T(2.4)) - T(0.055);
}

}  // namespace illum
