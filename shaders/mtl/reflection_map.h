// Reflection-map projections for `refl` (obj-mtl-spec.md §2.10, §5 items 54-55; DESIGN.md §5).
// All (u, v) returned here are IMAGE coordinates: u to the right, v DOWN from the top row, i.e.
// directly OIIO's (s, t) — no 1 − v flip is applied to them.
#pragma once

#include "core/math.h"

namespace illum::mtl {

// `refl -type sphere`: lat-long, +Y up, the same convention as src/lights/environment.cpp
// (without its rotation): u = 0.5 + atan2(d.x, −d.z)/(2π), v = acos(d.y)/π, v = 0 at +Y, so −Z
// is the image centre.
inline Vec2f latLongUv(const Vec3f& d) {
  float u = 0.5f + std::atan2(d.x, -d.z) * kInv2Pi;
  u -= std::floor(u);
  float v = std::acos(std::clamp(d.y, -1.0f, 1.0f)) * kInvPi;
  return {std::min(u, 0x1.fffffep-1f), std::min(v, 0x1.fffffep-1f)};
}

inline Vec3f latLongDirection(Vec2f uv) {
  float phi = (uv.x - 0.5f) * 2.0f * kPi, theta = uv.y * kPi;
  float st = std::sin(theta);
  return {st * std::sin(phi), std::cos(theta), -st * std::cos(phi)};
}

// Cube faces in MtlMaterial::reflCube order.
enum class CubeFace { Top = 0, Bottom = 1, Front = 2, Back = 3, Left = 4, Right = 5 };

// Face orientation: each face is the picture seen by a viewer at the centre looking OUT along
// the face's axis ("skybox" convention). For a face with forward F, right R and up U:
//   u = 0.5 + 0.5·(d·R)/(d·F),   v = 0.5 − 0.5·(d·U)/(d·F)   (v down).
//
//   face          F     R     U     meets (top edge / bottom edge of the image)
//   front  (-Z)  -Z    +X    +Y     top / bottom
//   back   (+Z)  +Z    -X    +Y     top / bottom
//   left   (-X)  -X    -Z    +Y     top / bottom
//   right  (+X)  +X    +Z    +Y     top / bottom
//   top    (+Y)  +Y    +X    +Z     back / front   (front's top row touches top's bottom row)
//   bottom (-Y)  -Y    +X    -Z     front / back   (front's bottom row touches bottom's top row)
//
// The four side faces form a continuous panorama left → front → right → back (each face's
// right edge meets the next face's left edge).
struct CubeAxes {
  Vec3f forward, right, up;
};

inline CubeAxes cubeFaceAxes(CubeFace f) {
  switch (f) {
    case CubeFace::Top:
      return {{0, 1, 0}, {1, 0, 0}, {0, 0, 1}};
    case CubeFace::Bottom:
      return {{0, -1, 0}, {1, 0, 0}, {0, 0, -1}};
    case CubeFace::Front:
      return {{0, 0, -1}, {1, 0, 0}, {0, 1, 0}};
    case CubeFace::Back:
      return {{0, 0, 1}, {-1, 0, 0}, {0, 1, 0}};
    case CubeFace::Left:
      return {{-1, 0, 0}, {0, 0, -1}, {0, 1, 0}};
    default:
      return {{1, 0, 0}, {0, 0, 1}, {0, 1, 0}};
  }
}

struct CubeLookup {
  CubeFace face;
  Vec2f uv;  // image coordinates on that face, [0,1]²
};

// The face a direction d lies in: the dominant axis (ties go X before Y before Z, any choice is
// continuous because both faces agree on the shared edge).
inline CubeFace cubeFaceOf(const Vec3f& d) {
  float ax = std::fabs(d.x), ay = std::fabs(d.y), az = std::fabs(d.z);
  if (ax >= ay && ax >= az) return d.x > 0 ? CubeFace::Right : CubeFace::Left;
  if (ay >= az) return d.y > 0 ? CubeFace::Top : CubeFace::Bottom;
  return d.z > 0 ? CubeFace::Back : CubeFace::Front;
}

// (u, v) of d projected onto a given face (valid when d·F > 0).
inline Vec2f cubeFaceUv(CubeFace f, const Vec3f& d) {
  CubeAxes a = cubeFaceAxes(f);
  float inv = 1.0f / dot(d, a.forward);
  float u = 0.5f + 0.5f * dot(d, a.right) * inv;
  float v = 0.5f - 0.5f * dot(d, a.up) * inv;
  return {std::clamp(u, 0.0f, 1.0f), std::clamp(v, 0.0f, 1.0f)};
}

inline CubeLookup cubeLookup(const Vec3f& d) {
  CubeFace f = cubeFaceOf(d);
  return {f, cubeFaceUv(f, d)};
}

// Inverse: the (unnormalised) direction through (u, v) of a face.
inline Vec3f cubeDirection(CubeFace f, Vec2f uv) {
  CubeAxes a = cubeFaceAxes(f);
  return a.forward + a.right * (2.0f * uv.x - 1.0f) - a.up * (2.0f * uv.y - 1.0f);
}

// `sharpness` (spec §2.5, 0..1000, default 60) read as a Phong exponent n and turned into an
// angular blur with the same mapping DESIGN.md §4 uses for Ns → roughness: σ = sqrt(2/(n+2))
// radians (n = 60: 0.18 rad, n = 1000: 0.045 rad). Negative values count as 0 (σ = 1 rad).
inline float sharpnessToBlurAngle(float sharpness) {
  return std::sqrt(2.0f / (std::max(sharpness, 0.0f) + 2.0f));
}

// That angle as an OIIO blur (a fraction of the image) per axis. Lat-long: the image spans 2π
// horizontally and π vertically. Cube face: near the centre u changes by 0.5 per radian.
struct BlurST {
  float s, t;
};
inline BlurST latLongBlur(float sharpness) {
  float a = sharpnessToBlurAngle(sharpness);
  return {a * kInv2Pi, a * kInvPi};
}
inline BlurST cubeFaceBlur(float sharpness) {
  float a = 0.5f * sharpnessToBlurAngle(sharpness);
  return {a, a};
}

}  // namespace illum::mtl
