// Pinhole perspective and orthographic cameras. Image row 0 is the top.
#pragma once

#include <cmath>

#include "core/math.h"
#include "scene/auto_view.h"
#include "scene/scene_description.h"

namespace illum {

struct CameraRay {
  Vec3f origin, direction;  // direction unit length
  // Ray differentials: the rays through the pixel one step right (x) and one step down (y),
  // for texture filter footprints at the first hit (Igehy 1999).
  Vec3f dxOrigin, dxDirection, dyOrigin, dyDirection;
};

struct Camera {
  bool orthographic = false;
  Vec3f origin, forward, right, up;  // right/up unit length
  float tanHalfFovY = 0.36397f;      // perspective
  float halfHeight = 1.0f;           // orthographic
  float aspect = 1.0f;
  int width = 1, height = 1;

  // (px, py) in pixel units: [0, width) x [0, height), y down.
  // `differentials`: also the offset rays (only texture filtering needs them).
  CameraRay generate(float px, float py, bool differentials = true) const {
    CameraRay r;
    primary(px, py, &r.origin, &r.direction);
    if (differentials) {
      primary(px + 1, py, &r.dxOrigin, &r.dxDirection);
      primary(px, py + 1, &r.dyOrigin, &r.dyDirection);
    }
    return r;
  }

  void primary(float px, float py, Vec3f* o, Vec3f* d) const {
    float sx = (2 * px / float(width) - 1) * aspect;
    float sy = 1 - 2 * py / float(height);
    if (orthographic) {
      *o = origin + right * (sx * halfHeight) + up * (sy * halfHeight);
      *d = forward;
      return;
    }
    *o = origin;
    *d = normalize(forward + right * (sx * tanHalfFovY) + up * (sy * tanHalfFovY));
  }
};

// Fills in what the scene file left out: `to` defaults to the bounds' centre, `from` to a point
// in the direction `autoView.toCamera` (scene/auto_view.h) at a distance that fits the bounding
// sphere in the vertical field of view, the up vector to the auto view's when camera.up was not
// given; the orthographic height defaults to the bounding sphere's diameter.
inline Camera makeCamera(const CameraDesc& desc, const Bounds3f& bounds, int width, int height,
                         const AutoView& autoView) {
  Camera cam;
  cam.width = width;
  cam.height = height;
  cam.aspect = float(width) / float(height);
  cam.orthographic = desc.type == "orthographic";
  Vec3f center = bounds.empty() ? Vec3f(0.0f) : bounds.center();
  float radius = bounds.empty() ? 1.0f : std::max(0.5f * length(bounds.diagonal()), 1e-6f);
  float halfFov = 0.5f * desc.fov * kPi / 180.0f;
  cam.tanHalfFovY = std::tan(halfFov);
  Vec3f to = desc.to ? *desc.to : center;
  float distance = cam.orthographic ? radius * 2.0f : radius / std::sin(halfFov) * 1.05f;
  Vec3f from = desc.from ? *desc.from : to + autoView.toCamera * distance;
  cam.origin = from;
  cam.forward = normalize(to - from);
  Vec3f up = desc.from ? normalize(desc.up) : autoView.imageUp;
  if (length(cross(cam.forward, up)) < 1e-6f)  // looking along `up`: pick another
    up = std::fabs(cam.forward.y) < 0.9f ? Vec3f(0, 1, 0) : Vec3f(0, 0, 1);
  cam.right = normalize(cross(cam.forward, up));
  cam.up = cross(cam.right, cam.forward);
  cam.halfHeight = desc.height ? 0.5f * *desc.height : radius * 1.05f;
  return cam;
}

}  // namespace illum
