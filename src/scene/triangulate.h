// Polygon triangulation for OBJ faces (obj-mtl-spec.md §1.5 RI): ear clipping in the
// polygon's best-fit plane (Newell normal), robust to collinear and repeated points.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/math.h"

namespace illum {

// Newell's normal: unnormalised, length = 2 x the area of the (planar) polygon.
Vec3f newellNormal(std::span<const Vec3f> points);

// Appends triangles as indices into `points` (0..n-1). The triangles keep the polygon's
// winding (CCW polygon about its Newell normal -> CCW triangles), cover it exactly when it is
// simple, and n-2 of them are always produced for n >= 3 (degenerate input gets a fan).
// Never loops forever.
void triangulatePolygon(std::span<const Vec3f> points,
                        std::vector<std::array<uint32_t, 3>>& triangles);

}  // namespace illum
