#include "app/studio.h"

#include <cmath>

#include "scene/mtl_parser.h"
#include "scene/supported_range.h"

namespace illum {

namespace {

float modelRadius(const Bounds3f& b) {
  return b.empty() ? 1.0f : std::max(0.5f * length(b.diagonal()), 1e-6f);
}

// The largest t <= want with every coordinate of from + dir * |t| (for the given axes' sum of
// |components|) inside the supported range (scene/supported_range.h), for models near its edge.
float withinRange(const Vec3f& from, const Vec3f& spread, float want) {
  float t = want;
  for (int k = 0; k < 3; ++k)
    if (spread[k] > 0)
      t = std::min(t, (0.99f * kMaxSceneCoordinate - std::fabs(from[k])) / spread[k]);
  return std::max(t, 0.0f);
}

}  // namespace

bool wantsStudio(const PreparedScene& scene) {
  const SceneDescription& d = scene.description;
  if (!d.sceneFile.empty() || !d.lights.empty() || d.environment.given) return false;
  for (const MaterialInterpretation& m : scene.interpretations)
    if (m.params.emissive()) return false;
  return true;
}

void addStudioGround(PreparedScene& scene) {
  const Bounds3f& b = scene.model.bounds;
  const Vec3f up = scene.autoView.up, front = scene.autoView.front;
  const Vec3f side = normalize(cross(up, front));
  const Vec3f c = b.empty() ? Vec3f(0.0f) : b.center();
  // The lowest corner of the bounds along `up`.
  float lowest = INFINITY;
  for (int k = 0; k < 8; ++k) {
    const Vec3f corner((k & 1) ? b.hi.x : b.lo.x, (k & 2) ? b.hi.y : b.lo.y,
                       (k & 4) ? b.hi.z : b.lo.z);
    lowest = std::min(lowest, dot(corner, up));
  }
  if (!std::isfinite(lowest)) lowest = 0;
  // A hair below the model (a thousandth of its radius, a fraction of a pixel in a framed
  // view): at its lowest point exactly, the ground was coplanar with the model's own floor or
  // base (a Cornell box, a flat tile lying on the ground plane) and the two fought, the
  // ground's grey showing through in speckles (a white quad rendered 0.32-0.84, a Cornell
  // floor some 22% too dark).
  lowest -= 1e-3f * modelRadius(b);
  const Vec3f centre = c - up * (dot(c, up) - lowest);
  const float half = withinRange(centre, abs(front) + abs(side), 12 * modelRadius(b));
  TriangleMesh& mesh = scene.model.mesh;
  const uint32_t base = uint32_t(mesh.positions.size());
  // Counter-clockwise seen from above: the ground faces up.
  for (const Vec3f& p : {centre - front * half - side * half, centre - front * half + side * half,
                         centre + front * half + side * half, centre + front * half - side * half})
    mesh.positions.push_back(p);
  uint32_t order[6] = {0, 1, 2, 0, 2, 3};
  const Vec3f n = cross(mesh.positions[base + 1] - mesh.positions[base],
                        mesh.positions[base + 2] - mesh.positions[base]);
  if (dot(n, up) < 0) std::swap(order[1], order[2]), std::swap(order[4], order[5]);
  if (!mesh.vertexColors.empty())
    for (int k = 0; k < 4; ++k) mesh.vertexColors.push_back(Vec3f(1.0f));

  Diagnostics ignored;
  MtlLibrary lib = parseMtlText("newmtl (studio ground)\nKd 0.35 0.35 0.35\n", "(studio)", ignored);
  const uint32_t material = uint32_t(scene.model.materials.size());
  scene.model.materials.push_back(lib.materials.at(0));
  if (scene.model.materialLibrary.size() + 1 == scene.model.materials.size())
    scene.model.materialLibrary.push_back(-1);  // (read from no file of the model's)
  scene.interpretations.push_back(
      interpretMtl(mtlInputsOf(scene.model.materials.back()), scene.policy));
  for (int t = 0; t < 2; ++t) {
    for (int k = 0; k < 3; ++k) {
      mesh.indices.push_back(base + order[3 * t + k]);
      mesh.normalIndices.push_back(-1);
      if (!mesh.texcoordIndices.empty()) mesh.texcoordIndices.push_back(-1);
    }
    mesh.materialIds.push_back(material);
    if (!mesh.faceIds.empty()) mesh.faceIds.push_back(0);
    if (!mesh.objectIds.empty()) mesh.objectIds.push_back(0);
  }
  if (scene.model.trianglesPerMaterial.size() == material)
    scene.model.trianglesPerMaterial.push_back(2);
  scene.groundMaterial = material;
  scene.studio = true;
}

LightDesc studioKeyLight(const PreparedScene& scene) {
  const AutoView& v = scene.autoView;
  const Bounds3f& b = scene.model.bounds;
  const float radius = modelRadius(b);
  const Vec3f target = b.empty() ? Vec3f(0.0f) : b.center();
  // The camera's direction on the horizon (the front for top and bottom views), and its left.
  Vec3f horizontal = v.toCamera - v.up * dot(v.toCamera, v.up);
  horizontal = length(horizontal) > 1e-3f ? normalize(horizontal) : v.front;
  const Vec3f left = normalize(cross(horizontal, v.up));
  const float az = 45 * kPi / 180, el = 50 * kPi / 180;
  const Vec3f toKey = normalize((horizontal * std::cos(az) + left * std::sin(az)) * std::cos(el) +
                                v.up * std::sin(el));
  const Vec3f e1 = normalize(cross(v.up, toKey));
  const Vec3f e2 = cross(toKey, e1);
  // The whole quad (half as wide as it is far) inside the supported range.
  const float distance = withinRange(target, abs(toKey) + (abs(e1) + abs(e2)) * 0.25f, 5 * radius);
  const float size = 0.5f * distance;
  LightDesc l;
  l.type = LightType::Quad;
  // cross(edge1, edge2) = -toKey: the quad emits towards the model.
  l.edge1 = e2 * size;
  l.edge2 = e1 * size;
  l.corner = target + toKey * distance - (l.edge1 + l.edge2) * 0.5f;
  // A small source: irradiance at the target is about L * size^2 / distance^2.
  l.intensity = kStudioKeyIrradiance * (distance * distance) / (size * size);
  l.color = Vec3f(1.0f);
  l.index = -1;
  return l;
}

}  // namespace illum
