// The lookdev stage's geometry (issue #10): a shader ball generated here, an optional ground
// plane and the grey-card / chrome-ball pair of --check. +Y up, the ball stands on y = 0 at the
// origin and faces the camera on +Z.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "core/math.h"
#include "scene/model.h"

namespace illum {

enum class BallShape { ShaderBall, Sphere, Cube, Plane };
std::optional<BallShape> parseBallShape(std::string_view name);
const char* ballShapeName(BallShape shape);

// Material slots of the stage mesh (TriangleMesh::materialIds): 0 is the model's default
// material, then the ball's material, the ground's and the two reference objects'.
inline constexpr uint32_t kStageBallMaterial = 1;
inline constexpr uint32_t kStageGroundMaterial = 2;
inline constexpr uint32_t kStageGreyCardMaterial = 3;
inline constexpr uint32_t kStageChromeMaterial = 4;
inline constexpr uint32_t kStageMaterialCount = 5;

struct StageGeometry {
  BallShape shape = BallShape::ShaderBall;
  bool ground = true;  // a 24 x 24 plane at y = 0
  bool check = false;  // grey card (18 % grey sphere) and chrome sphere beside the ball
  // Segments around the ball; 0: kDefaultBallSegments, or, on a LookdevStage, as many as
  // its view needs (ballSegmentsForView).
  int detail = 0;
};

inline constexpr int kDefaultBallSegments = 128;

// World size of one texture repeat (uv 0..1) on the ball: a quarter of the sphere's
// circumference, so four repeats run around it, with square texels at its equator. v grows
// upwards, u anticlockwise seen from above; the seam is at the back (-Z).
inline constexpr float kBallRadius = 0.8f;
inline constexpr float kUvTile = 0.5f * kPi * kBallRadius;

// --check's reference spheres stand on y = 0 at (-kCheckBallX, 0, kCheckBallZ) (the grey card)
// and (kCheckBallX, 0, kCheckBallZ) (chrome), kCheckBallRadius in radius.
inline constexpr float kCheckBallRadius = 0.22f;
inline constexpr float kCheckBallX = 1.2f, kCheckBallZ = 0.8f;

// The shader ball is a surface of revolution: a flat-topped base, a concave neck, a sphere
// with an inset band (a recessed ring with flat step walls) above its equator and, on top, a
// flat ring around a concave dish. Every triangle is wound anticlockwise seen from outside
// (closed, outward normals: glass works), with smooth normals inside each part and creases
// between parts.
TriangleMesh buildStageMesh(const StageGeometry& geometry, Bounds3f* bounds);

// The segments around a ball of radius kBallRadius that keep its outline within a quarter of a
// pixel of the true circle, seen from `distance` through a vertical field of view of tangent
// `tanHalfFovY` on an image `height` pixels tall: a polygon of n sides departs from its circle
// of r pixels by r (1 - cos(pi / n)). At least 48 (the shading normals, interpolated across a
// segment, then turn by under 8 degrees), at most 512.
int ballSegmentsForView(float distance, float tanHalfFovY, int height);

}  // namespace illum
