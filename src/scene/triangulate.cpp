#include "scene/triangulate.h"

#include <cmath>

namespace illum {

Vec3f newellNormal(std::span<const Vec3f> p) {
  Vec3f n(0.0f);
  size_t count = p.size();
  for (size_t i = 0; i < count; ++i) {
    const Vec3f& a = p[i];
    const Vec3f& b = p[(i + 1) % count];
    n.x += (a.y - b.y) * (a.z + b.z);
    n.y += (a.z - b.z) * (a.x + b.x);
    n.z += (a.x - b.x) * (a.y + b.y);
  }
  return n;
}

namespace {

struct P2 {
  double x, y;
};
double cross2(const P2& o, const P2& a, const P2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

void fan(size_t n, std::vector<std::array<uint32_t, 3>>& out) {
  for (uint32_t i = 1; i + 1 < n; ++i) out.push_back({0, i, i + 1});
}

}  // namespace

void triangulatePolygon(std::span<const Vec3f> points, std::vector<std::array<uint32_t, 3>>& out) {
  const size_t n = points.size();
  if (n < 3) return;
  if (n == 3) {
    out.push_back({0, 1, 2});
    return;
  }
  Vec3f normal = newellNormal(points);
  float len = length(normal);
  if (!(len > 0) || !std::isfinite(len)) return fan(n, out);  // degenerate: any split is fine
  normal /= len;
  if (n == 4) {
    // The diagonal from a reflex corner is the one inside (concave quad); else 0-2.
    auto turn = [&](size_t i) {
      const Vec3f& a = points[(i + 3) % 4];
      const Vec3f& b = points[i];
      const Vec3f& c = points[(i + 1) % 4];
      return dot(cross(b - a, c - b), normal);
    };
    if (turn(1) < 0 || turn(3) < 0) {
      out.push_back({0, 1, 3});
      out.push_back({1, 2, 3});
    } else {
      out.push_back({0, 1, 2});
      out.push_back({0, 2, 3});
    }
    return;
  }
  // Project onto the plane; in this frame the polygon winds counter-clockwise.
  Frame frame(normal);
  Vec3f origin = points[0];
  std::vector<P2> q(n);
  for (size_t i = 0; i < n; ++i) {
    Vec3f d = points[i] - origin;
    q[i] = {double(dot(d, frame.s)), double(dot(d, frame.t))};
  }
  // Scale-aware tolerance for "zero area".
  double minX = q[0].x, maxX = q[0].x, minY = q[0].y, maxY = q[0].y;
  for (auto& v : q)
    minX = std::min(minX, v.x), maxX = std::max(maxX, v.x), minY = std::min(minY, v.y),
    maxY = std::max(maxY, v.y);
  double extent = std::max(maxX - minX, maxY - minY);
  double eps = extent * extent * 1e-6;  // float input: areas below this count as zero

  std::vector<uint32_t> prev(n), next(n);
  for (size_t i = 0; i < n; ++i) {
    prev[i] = uint32_t((i + n - 1) % n);
    next[i] = uint32_t((i + 1) % n);
  }
  auto isEar = [&](uint32_t i, bool allowDegenerate) {
    uint32_t a = prev[i], c = next[i];
    double area = cross2(q[a], q[i], q[c]);
    if (area <= eps) return allowDegenerate && area > -eps;  // reflex (or flat)
    // No other remaining vertex inside or on the triangle (points equal to a corner are
    // duplicates and do not block).
    for (uint32_t k = next[c]; k != a; k = next[k]) {
      const P2& p = q[k];
      auto same = [&](const P2& r) { return p.x == r.x && p.y == r.y; };
      if (same(q[a]) || same(q[i]) || same(q[c])) continue;
      if (cross2(q[a], q[i], p) >= -eps && cross2(q[i], q[c], p) >= -eps &&
          cross2(q[c], q[a], p) >= -eps)
        return false;
    }
    return true;
  };
  size_t remaining = n;
  uint32_t cur = 0;
  size_t sinceLastEar = 0;
  bool relaxed = false;
  while (remaining > 3) {
    if (isEar(cur, relaxed)) {
      out.push_back({prev[cur], cur, next[cur]});
      next[prev[cur]] = next[cur];
      prev[next[cur]] = prev[cur];
      --remaining;
      cur = prev[cur];
      sinceLastEar = 0;
      relaxed = false;
      continue;
    }
    cur = next[cur];
    if (++sinceLastEar > remaining) {
      if (!relaxed) {
        relaxed = true;  // second chance: clip flat/degenerate corners
        sinceLastEar = 0;
        continue;
      }
      // Self-intersecting or otherwise hopeless: fan the rest.
      uint32_t a = cur;
      for (uint32_t b = next[a]; next[b] != a; b = next[b]) out.push_back({a, b, next[b]});
      return;
    }
  }
  out.push_back({prev[cur], cur, next[cur]});
}

}  // namespace illum
