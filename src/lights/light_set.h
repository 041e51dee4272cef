// Every light the path tracer can sample directly: emissive triangles (Ke), the scene file's
// point/spot/directional/sphere/quad lights and the environment. Lights are chosen in proportion
// to their power (DESIGN.md §6).
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"
#include "lights/distribution.h"
#include "lights/environment.h"
#include "scene/scene_description.h"

namespace illum {

enum class LightKind : uint8_t { Triangle, Point, Spot, Directional, Sphere, Environment };

struct Light {
  LightKind kind = LightKind::Point;
  bool twoSided = false;
  Vec3f radiance{0.0f};  // Le (area lights), I (point/spot), E (directional)
  Vec3f p0, e1, e2;      // triangle: p0 + b1 e1 + b2 e2
  Vec3f normal;          // triangle: unit, the emitting side
  float area = 0;
  Vec3f position;                    // point, spot, sphere centre
  float radius = 0;                  // sphere
  Vec3f direction;                   // spot, directional: the way the light travels
  float cosOuter = 0, cosInner = 1;  // spot cone
  int32_t meshTriangle = -1;         // an emissive mesh triangle's index in the mesh
};

struct LightSample {
  Vec3f wi;            // unit, from the shading point towards the light
  float distance = 0;  // to the sampled point; INFINITY for directional and environment
  Vec3f Li{0.0f};      // incident radiance (or intensity / r^2 for delta lights)
  float pdf = 0;       // solid angle, light choice included; for delta lights the choice
  bool delta = false;
  bool environment = false;  // from the environment (reachable by every BSDF lobe's rays)
  Vec3f lightPoint;          // sampled point (area lights), for offsetting the shadow ray end
  Vec3f lightNormal{0.0f};   // its normal; zero for point-like lights
  // On an emissive mesh triangle: its index and the point's barycentrics of vertices 1 and 2
  // (where map_Ke and map_d are looked up); else -1.
  int32_t meshTriangle = -1;
  float b1 = 0, b2 = 0;
};

struct LightSetInputs {
  // Emissive mesh triangles: positions/indices of the mesh and the per-triangle emission
  // (zero = not a light).
  const std::vector<Vec3f>* positions = nullptr;
  const std::vector<uint32_t>* indices = nullptr;
  std::vector<Vec3f> triangleEmission;  // one per mesh triangle (may be empty: none)
  std::vector<LightDesc> sceneLights;
  Environment environment;
  Bounds3f sceneBounds;
};

class LightSet {
 public:
  LightSet() = default;
  explicit LightSet(LightSetInputs inputs);

  bool empty() const { return lights_.empty(); }
  size_t size() const { return lights_.size(); }
  const Light& light(size_t i) const { return lights_[i]; }
  const Environment& environment() const { return environment_; }
  // The light-choice distribution (index = light index) and the environment's light index.
  const Distribution1D& distribution() const { return distribution_; }
  int environmentLight() const { return environmentLight_; }

  // `pre`: the environment's sample for u when it was drawn in advance
  // (Environment::sampleMany), used if the environment is chosen and pre->u is u.
  bool sample(const Vec3f& p, float uSelect, Vec2f u, LightSample& out,
              const EnvironmentSample* pre = nullptr) const;
  // A sample of light `index` alone; its pdf is multiplied by `pmf` (1: no light choice).
  bool sampleLight(size_t index, float pmf, const Vec3f& p, Vec2f u, LightSample& out,
                   const EnvironmentSample* pre = nullptr) const;

  // Light index of mesh triangle `tri`, of quad-light triangle `tri` (geometry built from
  // quadTriangles()), of sphere light `sphere`; -1 if not a light.
  int meshTriangleLight(uint32_t tri) const {
    return tri < meshTriangleLight_.size() ? meshTriangleLight_[tri] : -1;
  }
  int quadTriangleLight(uint32_t tri) const {
    return tri < quadTriangleLight_.size() ? quadTriangleLight_[tri] : -1;
  }
  int sphereLight(uint32_t sphere) const {
    return sphere < sphereLight_.size() ? sphereLight_[sphere] : -1;
  }

  // Geometry the ray scene must contain so that area lights are visible and can be hit.
  const std::vector<Vec3f>& quadPositions() const { return quadPositions_; }
  const std::vector<uint32_t>& quadIndices() const { return quadIndices_; }
  const std::vector<Vec3f>& sphereCenters() const { return sphereCenters_; }
  const std::vector<float>& sphereRadii() const { return sphereRadii_; }

  // Radiance leaving an area light towards `wo` (unit, pointing away from the light).
  Vec3f emitted(int lightIndex, const Vec3f& surfaceNormal, const Vec3f& wo) const;
  // Density (solid angle, light choice included) with which sample() from `from` would have
  // produced the point `hitPoint` (normal `hitNormal`) on area light `lightIndex`.
  float pdfArea(int lightIndex, const Vec3f& from, const Vec3f& hitPoint,
                const Vec3f& hitNormal) const;
  float pdfEnvironment(const Vec3f& direction) const;
  // The probability of choosing the environment among the lights: pdfEnvironment(d) is this
  // times environment().pdf(d).
  float environmentSelection() const;

 private:
  std::vector<Light> lights_;
  Distribution1D distribution_;
  Environment environment_;
  int environmentLight_ = -1;
  float sceneRadius_ = 1;
  Vec3f sceneCenter_;
  std::vector<int> meshTriangleLight_, quadTriangleLight_, sphereLight_;
  std::vector<Vec3f> quadPositions_;
  std::vector<uint32_t> quadIndices_;
  std::vector<Vec3f> sphereCenters_;
  std::vector<float> sphereRadii_;
};

}  // namespace illum
