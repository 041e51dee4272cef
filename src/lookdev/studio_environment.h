// The lookdev studio (issue #10): a lat-long HDR environment generated here, so that every
// lookdev render is lit the same way without shipping an image. Soft boxes (a large key at the
// camera's front left, a fill at its right, a rim strip behind and a small top light) over a
// dark backdrop with a bright horizon band and a grey floor. +Y up; the map's centre column
// looks towards -Z (lights/environment.h), so the camera on +Z sees the backdrop.
#pragma once

#include <string>

#include "core/math.h"
#include "film/image.h"

namespace illum {

// A version in the name: a change to the studio changes every lookdev image.
inline constexpr const char* kStudioName = "illum studio v1";

// Linear Rec.709 radiance towards `direction` (unit length, world space, no rotation).
Vec3f studioRadiance(const Vec3f& direction);

// The studio as a lat-long image, `width` x width / 2, each texel the mean of 2 x 2 samples.
ImageRGBA makeStudioEnvironment(int width = 1024);

}  // namespace illum
