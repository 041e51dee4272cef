// The coordinate range illum renders (issue: huge but finite coordinates crashed Embree).
//
// Embree rejects rays whose origin or direction components exceed about 1.8e18, and its
// triangle test forms triple products of coordinates relative to the ray origin, which overflow
// single precision (3.4e38) once differences reach about 7e12. Everything placed in the scene,
// vertices (after displacement), the camera and analytic lights, must therefore lie within
// ±kMaxSceneCoordinate; anything outside is a load error naming what is out of range, never a
// silent rescale.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/math.h"
#include "scene/scene_description.h"

namespace illum {

inline constexpr float kMaxSceneCoordinate = 1e12f;

// The largest colour component an MTL may give (Ka Kd Ks Ke Tf, after xyz or spectral
// conversion); larger ones are clamped with a warning. An emitter's radiance above about 1e12
// gives samples the film drops (film.h's kRadianceLimit); 1e10 leaves room for the light's
// selection and MIS weights.
inline constexpr float kMaxColorComponent = 1e10f;

inline bool withinSupportedRange(const Vec3f& p) {
  // NaN compares false, so non-finite points are outside too.
  return std::fabs(p.x) <= kMaxSceneCoordinate && std::fabs(p.y) <= kMaxSceneCoordinate &&
         std::fabs(p.z) <= kMaxSceneCoordinate;
}

// "vertex N at (x, y, z) is out of range: ...", N counting from 1 as OBJ `v` statements do.
std::string vertexOutOfRange(size_t number, const Vec3f& position);
// The first vertex of a mesh out of range (after displacement: the OBJ's own vertices are
// checked as they are read, ObjData::firstFarVertex), as a sentence for an error message;
// nullopt when all are in range.
std::optional<std::string> checkGeometryRange(const std::vector<Vec3f>& positions);
// The same for the camera position and the scene file's lights.
std::optional<std::string> checkPlacementRange(const Vec3f& cameraOrigin,
                                               const std::vector<LightDesc>& lights);

}  // namespace illum
