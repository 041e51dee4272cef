#include "lookdev/shader_ball.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace illum {

namespace {

// Appends vertices that share one index into positions, normals and texcoords, and
// triangles with a material; skips degenerate triangles (the poles of a revolution).
class MeshWriter {
 public:
  explicit MeshWriter(TriangleMesh& mesh) : m_(mesh) {}
  uint32_t vertex(const Vec3f& p, const Vec3f& n, Vec2f uv) {
    m_.positions.push_back(p);
    m_.normals.push_back(normalize(n));
    m_.texcoords.emplace_back(uv.x, uv.y, 0.0f);
    return uint32_t(m_.positions.size() - 1);
  }
  void triangle(uint32_t a, uint32_t b, uint32_t c, uint32_t material, bool uv = true) {
    const Vec3f &pa = m_.positions[a], &pb = m_.positions[b], &pc = m_.positions[c];
    if (lengthSquared(cross(pb - pa, pc - pa)) < 1e-14f) return;
    for (uint32_t i : {a, b, c}) {
      m_.indices.push_back(i);
      m_.normalIndices.push_back(int32_t(i));
      m_.texcoordIndices.push_back(uv ? int32_t(i) : -1);
    }
    m_.materialIds.push_back(material);
    m_.faceIds.push_back(uint32_t(m_.faceIds.size()));
    m_.objectIds.push_back(0);
  }
  // A quad a-b-c-d, anticlockwise seen from its front.
  void quad(uint32_t a, uint32_t b, uint32_t c, uint32_t d, uint32_t material, bool uv = true) {
    triangle(a, b, c, material, uv);
    triangle(a, c, d, material, uv);
  }

 private:
  TriangleMesh& m_;
};

// One smooth part of a profile: t in [0, 1] -> (radius, height), sampled `steps` times.
struct ProfilePart {
  std::function<Vec2f(float)> curve;
  int steps;
};

// Revolves the parts about +Y. Normals: the profile tangent turned outwards (the parts run
// from the bottom centre, out and up to the top centre). v is the arc length so far.
void revolve(MeshWriter& out, const std::vector<ProfilePart>& parts, Vec3f base, int segments,
             uint32_t material) {
  float arc = 0;
  // The seam's angle is computed once, so that its two columns meet exactly.
  std::vector<float> cosPhi(size_t(segments) + 1), sinPhi(size_t(segments) + 1);
  for (int j = 0; j <= segments; ++j) {
    // The seam (j = 0 and j = segments) at -Z, u anticlockwise seen from above.
    const float phi = 2 * kPi * float(j % segments) / float(segments) + 0.5f * kPi;
    cosPhi[size_t(j)] = std::cos(phi);
    sinPhi[size_t(j)] = -std::sin(phi);
  }
  std::optional<Vec2f> end;  // where the previous part ended: the next starts exactly there
  for (const ProfilePart& part : parts) {
    std::vector<std::vector<uint32_t>> rings;
    Vec2f previous = end.value_or(part.curve(0.0f));
    for (int i = 0; i <= part.steps; ++i) {
      const float t = float(i) / float(part.steps);
      const Vec2f q = i == 0 && end ? *end : part.curve(t);
      arc += length(Vec3f(q.x - previous.x, q.y - previous.y, 0.0f));
      previous = q;
      const float h = 1e-3f;
      const Vec2f a = part.curve(std::max(0.0f, t - h)), b = part.curve(std::min(1.0f, t + h));
      const Vec2f tangent(b.x - a.x, b.y - a.y);
      const Vec2f normal(tangent.y, -tangent.x);  // outwards for this orientation
      std::vector<uint32_t> ring;
      for (int j = 0; j <= segments; ++j) {
        const float c = cosPhi[size_t(j)], s = sinPhi[size_t(j)];
        const Vec3f p = base + Vec3f(q.x * c, q.y, q.x * s);
        const Vec3f n(normal.x * c, normal.y, normal.x * s);
        const float u = 2 * kPi * kBallRadius * float(j) / float(segments) / kUvTile;
        ring.push_back(out.vertex(p, n, {u, arc / kUvTile}));
      }
      rings.push_back(std::move(ring));
    }
    end = previous;
    for (size_t i = 0; i + 1 < rings.size(); ++i)
      for (int j = 0; j < segments; ++j)
        out.quad(rings[i][size_t(j)], rings[i][size_t(j) + 1], rings[i + 1][size_t(j) + 1],
                 rings[i + 1][size_t(j)], material);
  }
}

Vec2f lerp2(Vec2f a, Vec2f b, float t) { return {a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t}; }

std::vector<ProfilePart> shaderBallProfile() {
  const float R = kBallRadius, yc = 1.12f;  // the sphere
  auto sphereR = [=](float y, float radius) {
    return std::sqrt(std::max(0.0f, radius * radius - (y - yc) * (y - yc)));
  };
  // Sphere arc between heights y0 and y1 (by angle, so steps are even).
  auto arc = [=](float y0, float y1, float radius) {
    const float a0 = std::asin(std::clamp((y0 - yc) / radius, -1.0f, 1.0f));
    const float a1 = std::asin(std::clamp((y1 - yc) / radius, -1.0f, 1.0f));
    return [=](float t) {
      const float a = a0 + (a1 - a0) * t;
      return Vec2f(radius * std::cos(a), yc + radius * std::sin(a));
    };
  };
  const float baseR = 0.62f, baseH = 0.12f;
  const float neckTop = 0.40f, neckTopR = sphereR(neckTop, R);
  const float inset = 0.05f;
  const float band0 = yc + R * std::sin(0.17f), band1 = yc + R * std::sin(0.40f);
  const float top = yc + R * std::sin(1.08f), topR = sphereR(top, R);
  const float dishR = 0.55f * topR, dishDepth = 0.10f;
  const float rho = (dishR * dishR + dishDepth * dishDepth) / (2 * dishDepth);
  const Vec2f dishCentre(0.0f, top - dishDepth + rho);
  const float dishAngle = std::asin(dishR / rho);
  return {
      {[=](float t) {
         return lerp2({0, 0}, {baseR, 0}, t);
       },
       4},  // bottom disc
      {[=](float t) {
         return lerp2({baseR, 0}, {baseR, baseH}, t);
       },
       2},  // base side
      {[=](float t) {
         return lerp2({baseR, baseH}, {0.36f, baseH}, t);
       },
       3},             // base top: flat
      {[=](float t) {  // concave neck, bowed inwards
         return Vec2f(0.36f + (neckTopR - 0.36f) * t - 0.09f * std::sin(kPi * t),
                      baseH + (neckTop - baseH) * t);
       },
       12},
      {arc(neckTop, band0, R), 24},  // lower sphere
      {[=](float t) {
         return lerp2({sphereR(band0, R), band0}, {sphereR(band0, R - inset), band0}, t);
       },
       1},                                // inset ledge
      {arc(band0, band1, R - inset), 8},  // inset band
      {[=](float t) {
         return lerp2({sphereR(band1, R - inset), band1}, {sphereR(band1, R), band1}, t);
       },
       1},                       // inset lip
      {arc(band1, top, R), 24},  // upper sphere
      {[=](float t) {
         return lerp2({topR, top}, {dishR, top}, t);
       },
       2},             // flat top ring
      {[=](float t) {  // concave dish
         const float a = dishAngle * (1 - t);
         return Vec2f(dishCentre.x + rho * std::sin(a), dishCentre.y - rho * std::cos(a));
       },
       10},
  };
}

std::vector<ProfilePart> sphereProfile(float radius) {
  return {{[=](float t) {
             const float a = kPi * (t - 0.5f);
             return Vec2f(radius * std::cos(a), radius + radius * std::sin(a));
           },
           64}};
}

// An axis-aligned box turned by `turn` radians about +Y, uv per face in kUvTile units.
void box(MeshWriter& out, Vec3f centre, Vec3f half, float turn, uint32_t material) {
  const float c = std::cos(turn), s = std::sin(turn);
  auto world = [&](Vec3f p) { return centre + Vec3f(c * p.x + s * p.z, p.y, -s * p.x + c * p.z); };
  for (int axis = 0; axis < 3; ++axis)
    for (int sign = -1; sign <= 1; sign += 2) {
      Vec3f n(0.0f);
      n[axis] = float(sign);
      // Two axes spanning the face so that (du x dv) = n.
      Vec3f du(0.0f), dv(0.0f);
      const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      du[a1] = 1;
      dv[a2] = 1;
      if (sign < 0) std::swap(du, dv);
      if (axis == 0 || axis == 2) {  // side faces: v up
        dv = Vec3f(0, 1, 0);
        du = cross(dv, n);
      }
      const float su = std::fabs(dot(du, half)), sv = std::fabs(dot(dv, half));
      const Vec3f faceCentre = n * std::fabs(dot(n, half));
      const Vec3f nw = world(n) - world(Vec3f(0.0f));
      uint32_t v[4];
      const float corner[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
      for (int k = 0; k < 4; ++k) {
        const Vec3f p = faceCentre + du * (corner[k][0] * su) + dv * (corner[k][1] * sv);
        const Vec2f uv((corner[k][0] + 1) * su / kUvTile, (corner[k][1] + 1) * sv / kUvTile);
        v[k] = out.vertex(world(p), nw, uv);
      }
      out.quad(v[0], v[1], v[2], v[3], material);
    }
}

}  // namespace

std::optional<BallShape> parseBallShape(std::string_view name) {
  if (name == "shaderball") return BallShape::ShaderBall;
  if (name == "sphere") return BallShape::Sphere;
  if (name == "cube") return BallShape::Cube;
  if (name == "plane") return BallShape::Plane;
  return std::nullopt;
}

const char* ballShapeName(BallShape shape) {
  switch (shape) {
    case BallShape::ShaderBall:
      return "shaderball";
    case BallShape::Sphere:
      return "sphere";
    case BallShape::Cube:
      return "cube";
    case BallShape::Plane:
      return "plane";
  }
  return "?";
}

int ballSegmentsForView(float distance, float tanHalfFovY, int height) {
  constexpr float kOutlineError = 0.25f;  // pixels
  constexpr int kMin = 48, kMax = 512;
  const float radius = kBallRadius / (distance * tanHalfFovY) * 0.5f * float(height);
  if (!(radius > kOutlineError)) return kMin;
  const float n = kPi / std::acos(1.0f - kOutlineError / radius);
  return int(std::clamp(std::ceil(n), float(kMin), float(kMax)));
}

TriangleMesh buildStageMesh(const StageGeometry& g, Bounds3f* bounds) {
  TriangleMesh mesh;
  mesh.objectNames = {"(none)"};
  MeshWriter out(mesh);
  const int segments = g.detail > 0 ? std::max(8, g.detail) : kDefaultBallSegments;
  switch (g.shape) {
    case BallShape::ShaderBall:
      revolve(out, shaderBallProfile(), Vec3f(0.0f), segments, kStageBallMaterial);
      break;
    case BallShape::Sphere:
      revolve(out, sphereProfile(0.95f), Vec3f(0.0f), segments, kStageBallMaterial);
      break;
    case BallShape::Cube:
      box(out, Vec3f(0, 0.7f, 0), Vec3f(0.7f), 0.55f, kStageBallMaterial);
      break;
    case BallShape::Plane: {
      // A card 1.8 wide and tall, leaning back 15 degrees, facing +Z.
      const float lean = 0.26f, w = 0.9f, h = 1.8f;
      const Vec3f up(0, std::cos(lean), -std::sin(lean)), n(0, std::sin(lean), std::cos(lean));
      const Vec3f p0(-w, 0.05f, 0.2f);
      const uint32_t a = out.vertex(p0, n, {0, 0});
      const uint32_t b = out.vertex(p0 + Vec3f(2 * w, 0, 0), n, {2 * w / kUvTile, 0});
      const uint32_t c =
          out.vertex(p0 + Vec3f(2 * w, 0, 0) + up * h, n, {2 * w / kUvTile, h / kUvTile});
      const uint32_t d = out.vertex(p0 + up * h, n, {0, h / kUvTile});
      out.quad(a, b, c, d, kStageBallMaterial);
      break;
    }
  }
  if (g.check) {
    revolve(out, sphereProfile(kCheckBallRadius), Vec3f(-kCheckBallX, 0, kCheckBallZ), 48,
            kStageGreyCardMaterial);
    revolve(out, sphereProfile(kCheckBallRadius), Vec3f(kCheckBallX, 0, kCheckBallZ), 48,
            kStageChromeMaterial);
  }
  Bounds3f b;
  for (const Vec3f& p : mesh.positions) b.extend(p);  // the ball (and checks), not the ground
  if (g.ground) {
    const float s = 12.0f;
    const Vec3f n(0, 1, 0);
    const uint32_t a = out.vertex({-s, 0, s}, n, {0, 0}), c = out.vertex({s, 0, s}, n, {1, 0});
    const uint32_t d = out.vertex({s, 0, -s}, n, {1, 1}), e = out.vertex({-s, 0, -s}, n, {0, 1});
    out.quad(a, c, d, e, kStageGroundMaterial, false);
  }
  if (bounds) *bounds = b;
  // One spare element, as the mesh builder leaves: Embree then reads the positions in place
  // (RayScene::addTriangles), and the kernel loads corners with 16-byte loads.
  mesh.positions.reserve(mesh.positions.size() + 1);
  return mesh;
}

}  // namespace illum
