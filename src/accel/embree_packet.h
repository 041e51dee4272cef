// Embree's ray packet types and queries by width, for code that picks the width at compile
// time (accel/ray_scene.cpp, bench/ray_replay.cpp). Includes Embree: keep it out of headers
// other than accel's own .cpp files and bench tools (DESIGN.md §1).
#pragma once

#include <embree3/rtcore.h>

namespace illum::embree {

template <int W>
struct Packet;

// One specialisation per width Embree offers: RTCRayW, RTCRayHitW, rtcIntersectW, rtcOccludedW.
#define ILLUM_EMBREE_PACKET(W)                                                               \
  template <>                                                                                \
  struct Packet<W> {                                                                         \
    using Ray = RTCRay##W;                                                                   \
    using RayHit = RTCRayHit##W;                                                             \
    static void intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RayHit* r) { \
      rtcIntersect##W(valid, s, c, r);                                                       \
    }                                                                                        \
    static void occluded(const int* valid, RTCScene s, RTCIntersectContext* c, Ray* r) {     \
      rtcOccluded##W(valid, s, c, r);                                                        \
    }                                                                                        \
  };
ILLUM_EMBREE_PACKET(4)
ILLUM_EMBREE_PACKET(8)
ILLUM_EMBREE_PACKET(16)
#undef ILLUM_EMBREE_PACKET

}  // namespace illum::embree
