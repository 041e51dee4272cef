#include "scene/triangulate.h"

#include <algorithm>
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
  // Tolerances are relative to the corner's own edges (|sin| below 1e-7 counts as flat), so
  // polygons with many tiny corners are handled like coarse ones.
  constexpr double kFlatSine = 1e-7;
  auto edge = [&](uint32_t u, uint32_t v) { return std::hypot(q[u].x - q[v].x, q[u].y - q[v].y); };

  std::vector<uint32_t> prev(n), next(n);
  for (size_t i = 0; i < n; ++i) {
    prev[i] = uint32_t((i + n - 1) % n);
    next[i] = uint32_t((i + 1) % n);
  }
  // Twice the signed corner area, and the magnitude below which the corner counts as flat.
  auto cornerArea = [&](uint32_t i) { return cross2(q[prev[i]], q[i], q[next[i]]); };
  auto flatLimit = [&](uint32_t i) { return kFlatSine * edge(prev[i], i) * edge(i, next[i]); };

  // Only reflex (or flat) corners can lie inside an ear candidate of a simple polygon, so only
  // they are tested, found through a uniform grid over their positions: ear clipping stays
  // near-linear for polygons with many corners (a 10^6-corner face must not hang the load).
  // Corners never turn reflex while ears are clipped, so stale grid entries are filtered
  // lazily (clipped, or no longer reflex).
  std::vector<uint8_t> removed(n, 0), reflex(n, 0);
  std::vector<uint32_t> reflexList;
  for (uint32_t i = 0; i < n; ++i)
    if (cornerArea(i) <= flatLimit(i)) {
      reflexList.push_back(i);
      reflex[i] = 1;
    }
  if (reflexList.empty()) return fan(n, out);  // convex: any fan is correct
  size_t reflexCount = reflexList.size();
  const int grid = std::clamp(int(std::sqrt(double(reflexList.size()))), 1, 1024);
  const double cellW = std::max(maxX - minX, 1e-300) / grid;
  const double cellH = std::max(maxY - minY, 1e-300) / grid;
  auto cellX = [&](double x) { return std::clamp(int((x - minX) / cellW), 0, grid - 1); };
  auto cellY = [&](double y) { return std::clamp(int((y - minY) / cellH), 0, grid - 1); };
  std::vector<std::vector<uint32_t>> cells(size_t(grid) * size_t(grid));
  for (uint32_t i : reflexList) cells[size_t(cellY(q[i].y)) * grid + cellX(q[i].x)].push_back(i);

  auto isEar = [&](uint32_t i, bool allowDegenerate) {
    uint32_t a = prev[i], c = next[i];
    double area = cross2(q[a], q[i], q[c]);
    double flat = flatLimit(i);
    if (area <= flat) return allowDegenerate && area > -flat;  // reflex (or flat)
    // Containment tolerance scaled by the triangle's longest edge.
    const double longest = std::max({edge(a, i), edge(i, c), edge(c, a)});
    const double eps = kFlatSine * longest * longest;
    // No other remaining reflex corner inside or on the triangle (points equal to a corner
    // are duplicates and do not block).
    const double x0 = std::min({q[a].x, q[i].x, q[c].x}), x1 = std::max({q[a].x, q[i].x, q[c].x});
    const double y0 = std::min({q[a].y, q[i].y, q[c].y}), y1 = std::max({q[a].y, q[i].y, q[c].y});
    // The eps tolerance is an area; widen the box by a matching length.
    const double pad = 1e-6 * longest;
    for (int cy = cellY(y0 - pad); cy <= cellY(y1 + pad); ++cy)
      for (int cx = cellX(x0 - pad); cx <= cellX(x1 + pad); ++cx)
        for (uint32_t k : cells[size_t(cy) * grid + cx]) {
          if (k == a || k == i || k == c || removed[k]) continue;
          const P2& p = q[k];
          if (p.x < x0 - pad || p.x > x1 + pad || p.y < y0 - pad || p.y > y1 + pad) continue;
          auto same = [&](const P2& r) { return p.x == r.x && p.y == r.y; };
          if (same(q[a]) || same(q[i]) || same(q[c])) continue;
          if (cornerArea(k) > flatLimit(k)) continue;  // became convex: cannot block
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
      const uint32_t a = prev[cur], c = next[cur];
      out.push_back({a, cur, c});
      removed[cur] = 1;
      if (reflex[cur]) reflex[cur] = 0, --reflexCount;  // a flat corner clipped when relaxed
      next[a] = c;
      prev[c] = a;
      --remaining;
      // Clipping only ever makes the two neighbours more convex.
      for (uint32_t v : {a, c})
        if (reflex[v] && cornerArea(v) > flatLimit(v)) reflex[v] = 0, --reflexCount;
      cur = c;                      // a live corner
      if (reflexCount == 0) break;  // what remains is convex: fan it below
      // Go on past the far neighbour: clipping consecutive ears around one pivot would build
      // a fan of ever longer triangles (quadratic on polygons with many corners).
      cur = next[c];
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
      break;
    }
  }
  // The rest (a triangle, a convex remainder, or a hopeless case) as a fan around cur.
  const uint32_t a = cur;
  for (uint32_t b = next[a]; next[b] != a; b = next[b]) out.push_back({a, b, next[b]});
}

}  // namespace illum
