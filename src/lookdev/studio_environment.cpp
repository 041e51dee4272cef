#include "lookdev/studio_environment.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace illum {

namespace {

float smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3 - 2 * t);
}

// Direction of azimuth `az` (degrees from +Z towards +X: the camera's side of the stage is
// az 0, its left -90) and elevation `el` (degrees above the horizon).
Vec3f fromAngles(float az, float el) {
  const float a = az * kPi / 180, e = el * kPi / 180;
  return {std::cos(e) * std::sin(a), std::sin(e), std::cos(e) * std::cos(a)};
}

// A rectangular soft box seen from the centre: the gnomonic projection of `d` onto the plane
// facing `centre`, inside half-widths tan(halfX), tan(halfY), with edges softened over
// `soft` of that width.
struct SoftBox {
  Vec3f centre;
  float halfX, halfY;  // degrees
  Vec3f radiance;
};

const SoftBox kBoxes[] = {
    {normalize(fromAngles(-40, 32)), 20, 14, Vec3f(12.0f, 11.6f, 11.0f)},  // key
    {normalize(fromAngles(65, 18)), 16, 16, Vec3f(2.6f, 2.8f, 3.1f)},      // fill
    {normalize(fromAngles(160, 40)), 34, 5, Vec3f(9.0f)},                  // rim strip
    {normalize(fromAngles(0, 88)), 10, 10, Vec3f(4.0f)},                   // top
};

// A box's projection frame and half-widths, worked out once (the environment evaluates
// every box at four points per texel).
struct BoxFrame {
  Vec3f centre, right, up, radiance;
  float tx, ty;

  explicit BoxFrame(const SoftBox& b) : centre(b.centre), radiance(b.radiance) {
    const Vec3f up0 = std::fabs(centre.y) > 0.99f ? Vec3f(0, 0, 1) : Vec3f(0, 1, 0);
    right = normalize(cross(up0, centre));
    up = cross(centre, right);
    tx = std::tan(b.halfX * kPi / 180);
    ty = std::tan(b.halfY * kPi / 180);
  }
  float weight(const Vec3f& d) const {
    const float c = dot(d, centre);
    if (c <= 0) return 0;
    // Outside the box the weight is (1 - 1) * ... = 0 exactly: most directions stop here.
    const float x = std::fabs(dot(d, right) / c);
    if (x >= tx) return 0;
    const float y = std::fabs(dot(d, up) / c);
    if (y >= ty) return 0;
    const float soft = 0.15f;
    return (1 - smoothstep(tx * (1 - soft), tx, x)) * (1 - smoothstep(ty * (1 - soft), ty, y));
  }
};

const BoxFrame kFrames[] = {BoxFrame(kBoxes[0]), BoxFrame(kBoxes[1]), BoxFrame(kBoxes[2]),
                            BoxFrame(kBoxes[3])};

// The part of studioRadiance that depends only on the direction's height y: the backdrop or
// floor and the horizon band.
Vec3f backdrop(float y) {
  const float el = std::asin(std::clamp(y, -1.0f, 1.0f)) * 180 / kPi;
  Vec3f L;
  if (el >= 0) {  // backdrop, darker upwards, and the horizon's glow
    L = Vec3f(0.035f, 0.037f, 0.040f) + Vec3f(0.10f) * (1 - smoothstep(0, 40, el));
  } else {  // floor, darker downwards
    L = Vec3f(0.16f, 0.15f, 0.14f) * (1 - 0.6f * smoothstep(0, -70, el));
  }
  L += Vec3f(0.35f) * (1 - smoothstep(0, 2, std::fabs(el)));  // horizon band
  return L;
}

// The soft boxes added to the backdrop's L.
Vec3f withBoxes(const Vec3f& d, Vec3f L) {
  for (const BoxFrame& b : kFrames) L += b.radiance * b.weight(d);
  return L;
}

}  // namespace

Vec3f studioRadiance(const Vec3f& d) { return withBoxes(d, backdrop(d.y)); }

ImageRGBA makeStudioEnvironment(int width) {
  width = std::max(width, 8);
  const int height = width / 2;
  ImageRGBA image(width, height);
  // Each texel's four samples' directions, as lights/environment.cpp maps them (no rotation):
  // the azimuths' sines and cosines by column, the backdrop (which depends on the height only)
  // by row, worked out once. The same bits as studioRadiance at each sample, in a third of the
  // time; it is part of every lookdev's first pass.
  std::vector<float> sinPhi(2 * size_t(width)), cosPhi(2 * size_t(width));
  for (int x = 0; x < width; ++x)
    for (int sx = 0; sx < 2; ++sx) {
      const float u = (float(x) + 0.25f + 0.5f * float(sx)) / float(width);
      const float phi = (u - 0.5f) * 2 * kPi;
      sinPhi[2 * size_t(x) + size_t(sx)] = std::sin(phi);
      cosPhi[2 * size_t(x) + size_t(sx)] = std::cos(phi);
    }
  // Rows in parallel (each texel is its own pure function: the same bits on any thread count).
  tbb::parallel_for(0, height, [&](int y) {
    float sinTheta[2], cosTheta[2];
    Vec3f back[2];
    for (int sy = 0; sy < 2; ++sy) {
      const float v = (float(y) + 0.25f + 0.5f * float(sy)) / float(height);
      const float theta = v * kPi;
      sinTheta[sy] = std::sin(theta);
      cosTheta[sy] = std::cos(theta);
      back[sy] = backdrop(cosTheta[sy]);
    }
    for (int x = 0; x < width; ++x) {
      Vec3f sum(0.0f);
      for (int sy = 0; sy < 2; ++sy)
        for (int sx = 0; sx < 2; ++sx) {
          const size_t c = 2 * size_t(x) + size_t(sx);
          const Vec3f d(sinTheta[sy] * sinPhi[c], cosTheta[sy], -sinTheta[sy] * cosPhi[c]);
          sum += withBoxes(d, back[sy]);
        }
      float* p = image.at(x, y);
      p[0] = 0.25f * sum.x;
      p[1] = 0.25f * sum.y;
      p[2] = 0.25f * sum.z;
      p[3] = 1;
    }
  });
  return image;
}

}  // namespace illum
