#include "scene/auto_view.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/exact_sum.h"

namespace illum {

namespace {

constexpr float kDegrees = kPi / 180.0f;

// The area facing each axis direction (within 45 degrees), over the total area, in one pass
// over the triangles (3 position indices each). The areas are summed exactly (each rounded once
// to a multiple of a power of two fitted to the model's size, then added as integers), so the
// result depends neither on the thread count nor on the triangles' order: `illum info`, which
// reads a plain OBJ's triangles without building the mesh, finds the view the render finds.
struct Facing {
  ExactSum towards[3] = {0, 0, 0}, away[3] = {0, 0, 0}, total = 0;
  int frac = 0;
  void add(const Facing& o) {
    for (int k = 0; k < 3; ++k) towards[k] += o.towards[k], away[k] += o.away[k];
    total += o.total;
  }
  // Area facing +axis minus area facing -axis, over the total (axis: one of +-x, +-y, +-z).
  float asymmetry(const Vec3f& axis) const {
    for (int k = 0; k < 3; ++k)
      if (std::fabs(axis[k]) > 0.999f && total > 0) {
        const double a = float(fromExact(towards[k] - away[k], frac) / fromExact(total, frac));
        return float(axis[k] > 0 ? a : -a);
      }
    return 0.0f;
  }
};

// A length in double: in float the squares overflow for components beyond 1.8e19 (a model in
// large units).
double doubleLength(const Vec3f& v) {
  return std::sqrt(double(v.x) * v.x + double(v.y) * v.y + double(v.z) * v.z);
}

// Fraction bits for the areas of a model of this size. A triangle's area is at most
// diagonal^2 < 2^(2e), so each is below 2^90 at 2^-frac, and 2^32 of them below 2^122: within
// toExact's 2^126.
int areaFrac(const Bounds3f& bounds) {
  const double d = bounds.empty() ? 1.0 : doubleLength(bounds.diagonal());
  const int e = d > 0 && std::isfinite(d) ? std::ilogb(d) + 1 : 0;
  return 90 - 2 * e;
}

Facing facing(const std::vector<TriangleList>& lists, const Bounds3f& bounds) {
  constexpr size_t kBlock = 1 << 16, kAhead = 16;
  std::vector<std::pair<const TriangleList*, size_t>> blocks;  // (list, first triangle)
  for (const TriangleList& l : lists)
    for (size_t t = 0; t < l.count(); t += kBlock) blocks.emplace_back(&l, t);
  const int frac = areaFrac(bounds);
  std::vector<Facing> parts(blocks.size());
  tbb::parallel_for(size_t(0), blocks.size(), [&](size_t b) {
    Facing& f = parts[b];
    const TriangleList& tris = *blocks[b].first;
    const size_t end = std::min(tris.count(), blocks[b].second + kBlock);
    for (size_t t = blocks[b].second; t < end; ++t) {
      // The corners of a scan's triangles are scattered through the positions: fetch ahead.
      if (t + kAhead < end) tris.prefetch(t + kAhead);
      const Vec3f nrm = tris.normal(t);
      const double area = doubleLength(nrm);
      if (!(area > 0) || !std::isfinite(area)) continue;  // (toExact needs finite values)
      const ExactSum a = toExact(area, frac);
      f.total += a;
      // Within 45 degrees of the axis: the normal's component over its length beyond 0.7071.
      const double limit = 0.7071 * area;
      for (int k = 0; k < 3; ++k) {
        if (double(nrm[k]) > limit) f.towards[k] += a;
        if (double(nrm[k]) < -limit) f.away[k] += a;
      }
    }
  });
  Facing all;
  all.frac = frac;
  for (const Facing& f : parts) all.add(f);
  return all;
}

// The same for any direction (a custom up's front is not an axis).
float facingAsymmetry(const std::vector<TriangleList>& lists, const Bounds3f& bounds,
                      const Vec3f& axis) {
  const int frac = areaFrac(bounds);
  ExactSum up = 0, down = 0, total = 0;
  for (const TriangleList& tris : lists)
    for (size_t t = 0; t < tris.count(); ++t) {
      const Vec3f n = tris.normal(t);
      const double area = doubleLength(n);
      if (!(area > 0) || !std::isfinite(area)) continue;
      const ExactSum a = toExact(area, frac);
      total += a;
      const double c = dot(n, axis), limit = 0.7071 * area;
      if (c > limit) up += a;
      if (c < -limit) down += a;
    }
  return total > 0 ? float(fromExact(up - down, frac) / fromExact(total, frac)) : 0.0f;
}

}  // namespace

std::string axisName(const Vec3f& v) {
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k)
    if (std::fabs(v[k]) > 0.999f) return fmt::format("{}{}", v[k] < 0 ? '-' : '+', names[k]);
  return fmt::format("({:.3g}, {:.3g}, {:.3g})", v.x, v.y, v.z);
}

bool isAutoView(const std::string& name) {
  for (const char* v : {"three-quarter", "front", "back", "left", "right", "top", "bottom"})
    if (name == v) return true;
  return false;
}

AutoView chooseAutoView(const TriangleMesh& mesh, const Bounds3f& bounds, const CameraDesc& desc) {
  return chooseAutoView({TriangleList{&mesh.positions, &mesh.indices}}, bounds, desc);
}

AutoView chooseAutoView(const std::vector<TriangleList>& tris, const Bounds3f& bounds,
                        const CameraDesc& desc) {
  AutoView v;
  const Facing faces = facing(tris, bounds);
  const Vec3f ext = bounds.empty() ? Vec3f(1.0f) : bounds.diagonal();
  if (desc.upGiven) {
    v.up = normalize(desc.up);
    v.upReason = "camera.up / --up";
  } else {
    // Y is the OBJ convention: another axis needs clearly more surface facing it than facing
    // away (a ground plane, terrain, open tops) and clearly more than +Y has. The back wall of
    // an open box (a Cornell box: about 20% of its area faces +Z) is not enough.
    const float ay = faces.asymmetry({0, 1, 0}), az = faces.asymmetry({0, 0, 1});
    const struct {
      Vec3f axis;
      float asymmetry;
    } candidates[] = {{{0, -1, 0}, -ay}, {{0, 0, 1}, az}, {{0, 0, -1}, -az}};
    const auto* best = &candidates[0];
    for (const auto& c : candidates)
      if (c.asymmetry > best->asymmetry) best = &c;
    if (best->asymmetry > 0.3f && best->asymmetry > ay + 0.1f) {
      v.up = best->axis;
      v.upReason = fmt::format("{:.0f}% more of the surface faces {} than {}",
                               100 * best->asymmetry, axisName(v.up), axisName(-v.up));
    } else if (ext.z >= 3 * std::max(ext.x, ext.y)) {
      v.up = Vec3f(0, 0, 1);
      v.upReason = "the model is at least three times as tall along z as it is wide";
    } else {
      v.up = Vec3f(0, 1, 0);
      v.upReason = "the OBJ convention (nothing suggests another axis)";
    }
  }
  // Front: a fixed axis perpendicular to up.
  if (std::fabs(v.up.z) > 0.9f)
    v.front = Vec3f(0, v.up.z > 0 ? -1.0f : 1.0f, 0);
  else if (std::fabs(v.up.y) > 0.9f || std::fabs(v.up.x) > 0.9f)
    v.front = Vec3f(0, 0, 1);
  else
    v.front = normalize(cross(v.up, cross(Vec3f(0, 0, 1), v.up)));
  v.front = normalize(v.front - v.up * dot(v.front, v.up));
  const Vec3f right = normalize(cross(-v.front, v.up));  // the camera's right seen from the front

  v.imageUp = v.up;
  const std::string& view = desc.view;
  if (view == "front")
    v.toCamera = v.front;
  else if (view == "back")
    v.toCamera = -v.front;
  else if (view == "right")
    v.toCamera = right;
  else if (view == "left")
    v.toCamera = -right;
  else if (view == "top")
    v.toCamera = v.up, v.imageUp = -v.front;
  else if (view == "bottom")
    v.toCamera = -v.up, v.imageUp = v.front;
  else {
    const float az = 35 * kDegrees, el = 25 * kDegrees;
    v.toCamera = normalize((v.front * std::cos(az) + right * std::sin(az)) * std::cos(el) +
                           v.up * std::sin(el));
  }
  v.viewReason = view;
  // A model that opens towards the front (a room, a Cornell box: its back wall faces the
  // front with nothing facing back) is seen from the front, into the opening; from three
  // quarters the camera would see a side wall's outside. (The corpus Cornell boxes: 0.18 for
  // the empty ones, 0.14-0.15 with blocks, spheres or water inside; a closed model is near 0.)
  const bool axisFront = std::fabs(v.front.x) > 0.999f || std::fabs(v.front.y) > 0.999f ||
                         std::fabs(v.front.z) > 0.999f;
  const float frontFacing =
      axisFront ? faces.asymmetry(v.front) : facingAsymmetry(tris, bounds, v.front);
  if (view == "three-quarter" && frontFacing > 0.12f) {
    v.toCamera = v.front;
    v.viewReason = "front (the model opens towards the front, like a room)";
  } else if (view == "three-quarter") {
    // A flat, axis-aligned model seen from within 30 degrees of its plane is turned towards its
    // normal, so it is never seen edge-on.
    const float largest = std::max({ext.x, ext.y, ext.z});
    for (int k = 0; k < 3; ++k) {
      if (!(ext[k] <= 1e-3f * largest)) continue;
      Vec3f n(0.0f);
      n[k] = 1;
      const float c = dot(v.toCamera, n);
      if (std::fabs(c) < 0.5f) {
        v.toCamera = normalize(v.toCamera + n * (c >= 0 ? 1.0f : -1.0f));
        v.viewReason += fmt::format(", turned towards the flat model's normal {}", axisName(n));
      }
    }
  }
  return v;
}

}  // namespace illum
