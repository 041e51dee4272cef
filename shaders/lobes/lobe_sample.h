// What every lobe's sample() returns, in the local shading frame.
#pragma once

#include "core/math.h"

namespace illum {

struct LobeSample {
  Vec3f wi;
  Vec3f weight;   // f * |cos theta_i| / pdf (the lobe's own weight not included)
  float pdf = 0;  // solid-angle density; for delta lobes 1 (a discrete choice)
  bool delta = false;
};

}  // namespace illum
