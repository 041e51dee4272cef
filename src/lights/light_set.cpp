#include "lights/light_set.h"

#include "core/warp.h"

namespace illum {

namespace {

Light makeTriangle(const Vec3f& a, const Vec3f& b, const Vec3f& c, const Vec3f& Le, bool twoSided) {
  Light l;
  l.kind = LightKind::Triangle;
  l.p0 = a;
  l.e1 = b - a;
  l.e2 = c - a;
  Vec3f n = cross(l.e1, l.e2);
  l.area = 0.5f * length(n);
  l.normal = normalize(n);
  l.radiance = Le;
  l.twoSided = twoSided;
  return l;
}

float smoothStep(float a, float b, float x) {
  if (b <= a) return x >= b ? 1.0f : 0.0f;
  float t = clamp01((x - a) / (b - a));
  return t * t * (3 - 2 * t);
}

}  // namespace

LightSet::LightSet(LightSetInputs in) : environment_(std::move(in.environment)) {
  if (!in.sceneBounds.empty()) {
    sceneCenter_ = in.sceneBounds.center();
    sceneRadius_ = std::max(0.5f * length(in.sceneBounds.diagonal()), 1e-3f);
  }
  std::vector<float> power;

  if (in.positions && in.indices && !in.triangleEmission.empty()) {
    const auto& P = *in.positions;
    const auto& I = *in.indices;
    meshTriangleLight_.assign(I.size() / 3, -1);
    for (size_t t = 0; t < I.size() / 3; ++t) {
      const Vec3f& Le = in.triangleEmission[t];
      if (maxComponent(Le) <= 0) continue;
      Light l = makeTriangle(P[I[3 * t]], P[I[3 * t + 1]], P[I[3 * t + 2]], Le, false);
      if (!(l.area > 0)) continue;  // degenerate: can't be hit nor sampled
      meshTriangleLight_[t] = int(lights_.size());
      l.meshTriangle = int32_t(t);
      lights_.push_back(l);
      power.push_back(luminance(Le) * l.area * kPi);
    }
  }

  const float diskArea = kPi * sceneRadius_ * sceneRadius_;
  for (const LightDesc& d : in.sceneLights) {
    const Vec3f value = d.color * d.intensity;
    switch (d.type) {
      case LightType::Point: {
        Light l;
        l.kind = LightKind::Point;
        l.position = d.position;
        l.radiance = value;
        lights_.push_back(l);
        power.push_back(4 * kPi * luminance(value));
        break;
      }
      case LightType::Spot: {
        Light l;
        l.kind = LightKind::Spot;
        l.position = d.position;
        l.direction = normalize(d.direction);
        l.radiance = value;
        l.cosOuter = std::cos(d.coneAngle * kPi / 180.0f);
        l.cosInner = std::cos((d.coneAngle - d.coneFalloff) * kPi / 180.0f);
        lights_.push_back(l);
        power.push_back(2 * kPi * (1 - 0.5f * (l.cosOuter + l.cosInner)) * luminance(value));
        break;
      }
      case LightType::Directional: {
        Light l;
        l.kind = LightKind::Directional;
        l.direction = normalize(d.direction);
        l.radiance = value;
        lights_.push_back(l);
        power.push_back(diskArea * luminance(value));
        break;
      }
      case LightType::Sphere: {
        Light l;
        l.kind = LightKind::Sphere;
        l.position = d.position;
        l.radius = d.radius;
        l.radiance = value;
        sphereLight_.push_back(int(lights_.size()));
        sphereCenters_.push_back(d.position);
        sphereRadii_.push_back(d.radius);
        lights_.push_back(l);
        power.push_back(luminance(value) * 4 * kPi * d.radius * d.radius * kPi);
        break;
      }
      case LightType::Quad: {
        Vec3f a = d.corner, b = d.corner + d.edge1, c = d.corner + d.edge1 + d.edge2,
              e = d.corner + d.edge2;
        uint32_t base = uint32_t(quadPositions_.size());
        for (const Vec3f& p : {a, b, c, e}) quadPositions_.push_back(p);
        for (uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) quadIndices_.push_back(base + k);
        for (int tri = 0; tri < 2; ++tri) {
          Light l = tri == 0 ? makeTriangle(a, b, c, value, d.twoSided)
                             : makeTriangle(a, c, e, value, d.twoSided);
          quadTriangleLight_.push_back(int(lights_.size()));
          lights_.push_back(l);
          power.push_back(luminance(value) * l.area * kPi * (d.twoSided ? 2.0f : 1.0f));
        }
        break;
      }
    }
  }

  if (environment_.active() && environment_.averageLuminance() > 0) {
    Light l;
    l.kind = LightKind::Environment;
    environmentLight_ = int(lights_.size());
    lights_.push_back(l);
    power.push_back(environment_.averageLuminance() * kPi * 4 * diskArea);
  }
  // Light selection: lights at infinity (the environment, directional lights) against the
  // finite ones. Their power grows with the scene's bounding disk, so one large surface (a
  // ground plane, the default studio's ground) made the environment take nearly every light
  // sample from a key light that lit everything the camera saw: direct light ten to twenty
  // times noisier. As pbrt-v4's light sampler does, the finite lights together are weighed as
  // one light at infinity: with k lights at infinity, each of them is chosen with probability
  // 1 / (k + 1) on average (split among them by power, which is then independent of the
  // bounds), and the finite lights share the remaining 1 / (k + 1) by power.
  double finite = 0, infinite = 0;
  size_t infiniteCount = 0;
  for (size_t i = 0; i < lights_.size(); ++i) {
    const bool atInfinity =
        lights_[i].kind == LightKind::Environment || lights_[i].kind == LightKind::Directional;
    (atInfinity ? infinite : finite) += double(power[i]);
    infiniteCount += atInfinity;
  }
  if (finite > 0 && infinite > 0) {
    const double scale = double(infiniteCount) * finite / infinite;
    for (size_t i = 0; i < lights_.size(); ++i)
      if (lights_[i].kind == LightKind::Environment || lights_[i].kind == LightKind::Directional)
        power[i] = float(double(power[i]) * scale);
  }
  distribution_.build(power);
}

Vec3f LightSet::emitted(int index, const Vec3f& surfaceNormal, const Vec3f& wo) const {
  const Light& l = lights_[size_t(index)];
  if (l.kind == LightKind::Triangle) {
    float c = dot(l.normal, wo);
    return (c > 0 || (l.twoSided && c < 0)) ? l.radiance : Vec3f(0.0f);
  }
  if (l.kind == LightKind::Sphere) return dot(surfaceNormal, wo) > 0 ? l.radiance : Vec3f(0.0f);
  return Vec3f(0.0f);
}

bool LightSet::sample(const Vec3f& p, float uSelect, Vec2f u, LightSample& out,
                      const EnvironmentSample* pre) const {
  if (lights_.empty()) return false;
  float pmf = 0;
  size_t index = distribution_.sampleDiscrete(uSelect, &pmf);
  if (!(pmf > 0)) return false;
  return sampleLight(index, pmf, p, u, out, pre);
}

bool LightSet::sampleLight(size_t index, float pmf, const Vec3f& p, Vec2f u, LightSample& out,
                           const EnvironmentSample* pre) const {
  const Light& l = lights_[index];
  out.environment = l.kind == LightKind::Environment;
  out.meshTriangle = l.meshTriangle;
  switch (l.kind) {
    case LightKind::Triangle: {
      Vec2f b = squareToTriangle(u);
      out.b1 = b.x, out.b2 = b.y;
      Vec3f q = l.p0 + l.e1 * b.x + l.e2 * b.y;
      Vec3f d = q - p;
      float dist2 = lengthSquared(d);
      if (!(dist2 > 0)) return false;
      float dist = std::sqrt(dist2);
      out.wi = d / dist;
      float cosL = -dot(l.normal, out.wi);
      if (cosL <= 0 && !l.twoSided) return false;
      cosL = std::fabs(cosL);
      if (cosL <= 0) return false;
      out.distance = dist;
      out.Li = l.radiance;
      out.pdf = pmf * dist2 / (cosL * l.area);
      out.delta = false;
      out.lightPoint = q;
      out.lightNormal = l.normal;
      return true;
    }
    case LightKind::Point:
    case LightKind::Spot: {
      Vec3f d = l.position - p;
      float dist2 = lengthSquared(d);
      if (!(dist2 > 0)) return false;
      float dist = std::sqrt(dist2);
      out.wi = d / dist;
      Vec3f I = l.radiance;
      if (l.kind == LightKind::Spot)
        I = I * smoothStep(l.cosOuter, l.cosInner, dot(-out.wi, l.direction));
      if (isBlack(I)) return false;
      out.distance = dist;
      out.Li = I / dist2;
      out.pdf = pmf;
      out.delta = true;
      out.lightPoint = l.position;
      out.lightNormal = Vec3f(0.0f);
      return true;
    }
    case LightKind::Directional: {
      out.wi = -l.direction;
      out.distance = INFINITY;
      out.Li = l.radiance;
      out.pdf = pmf;
      out.delta = true;
      out.lightNormal = Vec3f(0.0f);
      return true;
    }
    case LightKind::Sphere: {
      Vec3f toCenter = l.position - p;
      float dist2 = lengthSquared(toCenter);
      float r2 = l.radius * l.radius;
      if (dist2 <= r2 * 1.0001f) return false;  // inside the light: reached by BSDF sampling
      float dist = std::sqrt(dist2);
      // Uniform sampling of the cone the sphere subtends.
      float sin2Max = r2 / dist2;
      float cosMax = safeSqrt(1 - sin2Max);
      Frame f(toCenter / dist);
      Vec3f local = squareToUniformCone(u, cosMax);
      out.wi = normalize(f.toWorld(local));
      // Distance to the near intersection with the sphere.
      float b = dot(out.wi, toCenter);
      float disc = b * b - (dist2 - r2);
      float t = b - safeSqrt(disc);
      out.distance = t;
      out.lightPoint = p + out.wi * t;
      out.lightNormal = normalize(out.lightPoint - l.position);
      out.Li = l.radiance;
      out.pdf = pmf * uniformConePdf(cosMax);
      out.delta = false;
      return true;
    }
    case LightKind::Environment: {
      Vec3f dir, L;
      float pdf = 0;
      if (pre && pre->u.x == u.x && pre->u.y == u.y) {
        if (!pre->ok) return false;
        dir = pre->direction, L = pre->radiance, pdf = pre->pdf;
      } else if (!environment_.sample(u, &dir, &L, &pdf)) {
        return false;
      }
      if (!(pdf > 0)) return false;
      out.wi = dir;
      out.distance = INFINITY;
      out.Li = L;
      out.pdf = pmf * pdf;
      out.delta = false;
      out.lightNormal = Vec3f(0.0f);
      return true;
    }
  }
  return false;
}

float LightSet::pdfArea(int index, const Vec3f& from, const Vec3f& hitPoint,
                        const Vec3f& hitNormal) const {
  if (index < 0) return 0;
  const Light& l = lights_[size_t(index)];
  float pmf = distribution_.probability(size_t(index));
  if (l.kind == LightKind::Triangle) {
    Vec3f d = hitPoint - from;
    float dist2 = lengthSquared(d);
    float cosL = std::fabs(dot(l.normal, normalize(d)));
    if (cosL <= 0) return 0;
    return pmf * dist2 / (cosL * l.area);
  }
  if (l.kind == LightKind::Sphere) {
    float dist2 = lengthSquared(l.position - from);
    float r2 = l.radius * l.radius;
    if (dist2 <= r2 * 1.0001f) return 0;
    float cosMax = safeSqrt(1 - r2 / dist2);
    return pmf * uniformConePdf(cosMax);
  }
  return 0;
}

float LightSet::environmentSelection() const {
  return environmentLight_ < 0 ? 0.0f : distribution_.probability(size_t(environmentLight_));
}

float LightSet::pdfEnvironment(const Vec3f& direction) const {
  if (environmentLight_ < 0) return 0;
  return environmentSelection() * environment_.pdf(direction);
}

}  // namespace illum
