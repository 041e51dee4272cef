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

// A triangle (counter-clockwise) widened by the tolerances of the ear test: `eps` on the
// doubled signed areas, `pad` on its bounding box.
struct Triangle2 {
  P2 a, b, c;
  double eps, pad;
  bool contains(const P2& p) const {
    return cross2(a, b, p) >= -eps && cross2(b, c, p) >= -eps && cross2(c, a, p) >= -eps;
  }
};

// Whether some point of the box [lo, hi] may pass Triangle2::contains: the box is outside if
// its corner furthest to the left of one edge is still right of it (cross2 is linear in p).
bool mayOverlap(const Triangle2& t, const P2& lo, const P2& hi) {
  if (hi.x < std::min({t.a.x, t.b.x, t.c.x}) - t.pad ||
      lo.x > std::max({t.a.x, t.b.x, t.c.x}) + t.pad ||
      hi.y < std::min({t.a.y, t.b.y, t.c.y}) - t.pad ||
      lo.y > std::max({t.a.y, t.b.y, t.c.y}) + t.pad)
    return false;
  auto leftOf = [&](const P2& u, const P2& v) {
    const P2 p{v.y > u.y ? lo.x : hi.x, v.x > u.x ? hi.y : lo.y};
    return cross2(u, v, p) >= -t.eps;
  };
  return leftOf(t.a, t.b) && leftOf(t.b, t.c) && leftOf(t.c, t.a);
}

// A static 2-d tree over the reflex corners: median splits along the longer side, tight
// boxes, and per node the count of corners still reflex, so that corners which were clipped
// or turned convex drop out of the search. A query visits only nodes whose box meets the
// triangle, so long thin ears (fans along a row of reflex corners, as in a comb) cost about
// log n, where a uniform grid or a bounding-box scan would visit the whole row.
class ReflexTree {
 public:
  ReflexTree(const std::vector<P2>& q, std::vector<uint32_t> ids)
      : q_(q), ids_(std::move(ids)), leafOf_(q.size(), 0) {
    nodes_.reserve(2 * ids_.size() / kLeafSize + 2);
    build(0, uint32_t(ids_.size()), kNone);
  }

  // Corner k (in the tree) is no longer reflex.
  void remove(uint32_t k) {
    for (uint32_t node = leafOf_[k]; node != kNone; node = nodes_[node].parent) --nodes_[node].live;
  }

  // Whether blocks(k) holds for some corner k still flagged in `reflex` whose box may meet t.
  template <class Blocks>
  bool findBlocker(const Triangle2& t, const std::vector<uint8_t>& reflex, Blocks&& blocks) const {
    uint32_t stack[64];  // depth <= log2(n) + 1 with median splits
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes_[stack[--top]];
      if (node.live == 0 || !mayOverlap(t, node.lo, node.hi)) continue;
      if (node.left == kNone) {
        for (uint32_t j = node.begin; j < node.end; ++j)
          if (reflex[ids_[j]] && blocks(ids_[j])) return true;
        continue;
      }
      stack[top++] = node.left;
      stack[top++] = node.right;
    }
    return false;
  }

 private:
  static constexpr uint32_t kNone = ~0u;
  static constexpr uint32_t kLeafSize = 8;
  struct Node {
    P2 lo, hi;
    uint32_t begin, end, live, parent, left = kNone, right = kNone;
  };

  uint32_t build(uint32_t begin, uint32_t end, uint32_t parent) {
    const uint32_t index = uint32_t(nodes_.size());
    Node node{q_[ids_[begin]], q_[ids_[begin]], begin, end, end - begin, parent};
    for (uint32_t j = begin; j < end; ++j) {
      const P2& p = q_[ids_[j]];
      node.lo = {std::min(node.lo.x, p.x), std::min(node.lo.y, p.y)};
      node.hi = {std::max(node.hi.x, p.x), std::max(node.hi.y, p.y)};
    }
    nodes_.push_back(node);
    if (end - begin <= kLeafSize) {
      for (uint32_t j = begin; j < end; ++j) leafOf_[ids_[j]] = index;
      return index;
    }
    // Ties broken by index, so the tree (and the triangles) depend only on the input.
    const bool alongX = node.hi.x - node.lo.x >= node.hi.y - node.lo.y;
    auto less = [&](uint32_t u, uint32_t v) {
      const double pu = alongX ? q_[u].x : q_[u].y, pv = alongX ? q_[v].x : q_[v].y;
      return pu < pv || (pu == pv && u < v);
    };
    const uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(ids_.begin() + begin, ids_.begin() + mid, ids_.begin() + end, less);
    const uint32_t left = build(begin, mid, index);
    const uint32_t right = build(mid, end, index);
    nodes_[index].left = left;
    nodes_[index].right = right;
    return index;
  }

  const std::vector<P2>& q_;
  std::vector<uint32_t> ids_;
  std::vector<uint32_t> leafOf_;
  std::vector<Node> nodes_;
};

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
  // they are tested, through a 2-d tree over their positions (a 10^6-corner face must not hang
  // the load). Corners never turn reflex while ears are clipped, so the tree only loses them.
  std::vector<uint8_t> removed(n, 0), reflex(n, 0);
  std::vector<uint32_t> reflexList;
  for (uint32_t i = 0; i < n; ++i)
    if (cornerArea(i) <= flatLimit(i)) {
      reflexList.push_back(i);
      reflex[i] = 1;
    }
  if (reflexList.empty()) return fan(n, out);  // convex: any fan is correct
  size_t reflexCount = reflexList.size();
  ReflexTree tree(q, std::move(reflexList));

  auto isEar = [&](uint32_t i, bool allowDegenerate) {
    uint32_t a = prev[i], c = next[i];
    double area = cross2(q[a], q[i], q[c]);
    double flat = flatLimit(i);
    // Reflex (or flat). >=: a corner with a side of length 0 (a repeated corner) has flat == 0;
    // clipping it leaves the same polygon.
    if (area <= flat) return allowDegenerate && area >= -flat;
    // Containment tolerance scaled by the triangle's longest edge.
    const double longest = std::max({edge(a, i), edge(i, c), edge(c, a)});
    const double eps = kFlatSine * longest * longest;
    // No other remaining reflex corner inside or on the triangle (points equal to a corner
    // are duplicates and do not block).
    const Triangle2 tri{q[a], q[i], q[c], eps, 1e-6 * longest};
    return !tree.findBlocker(tri, reflex, [&](uint32_t k) {
      if (k == a || k == i || k == c) return false;
      const P2& p = q[k];
      auto same = [&](const P2& r) { return p.x == r.x && p.y == r.y; };
      return !(same(q[a]) || same(q[i]) || same(q[c])) && tri.contains(p);
    });
  };
  auto isFlat = [&](uint32_t i) { return std::abs(cornerArea(i)) <= flatLimit(i); };

  // Clipping an ear changes only its neighbours' corners, so only they are tested again
  // (Eberly, "Triangulation by Ear Clipping"): corners to test wait in `pending`, first
  // in, first out, so clipping goes on round the polygon instead of fanning about one pivot
  // (a fan of ever longer triangles). Flat corners failing the strict test wait in `flats`
  // and are clipped (a zero-area triangle) only when no strict candidate is left. When both
  // are empty every corner is tested again (an ear can also appear when a corner inside its
  // triangle is clipped); a full round that clips nothing means a hopeless polygon. A corner
  // queued again is tested at its last place only: after an ear the walk goes on past its far
  // neighbour, not round it.
  std::vector<uint32_t> pending, flats, queuedAt(n);
  pending.reserve(n);
  auto enqueue = [&](uint32_t v) {
    queuedAt[v] = uint32_t(pending.size());
    pending.push_back(v);
  };
  for (uint32_t i = 0; i < n; ++i) enqueue(i);
  size_t head = 0, flatHead = 0;
  size_t remaining = n;
  uint32_t cur = 0;  // a live corner
  bool clippedSinceRound = false;
  auto clip = [&](uint32_t i) {
    const uint32_t a = prev[i], c = next[i];
    out.push_back({a, i, c});
    removed[i] = 1;
    next[a] = c;
    prev[c] = a;
    --remaining;
    // Clipping only ever makes the two neighbours more convex.
    for (uint32_t v : {i, a, c})
      if (reflex[v] && (v == i || cornerArea(v) > flatLimit(v))) {
        reflex[v] = 0, --reflexCount;
        tree.remove(v);
      }
    enqueue(a);
    enqueue(c);
    cur = c;
    clippedSinceRound = true;
  };
  while (remaining > 3 && reflexCount > 0) {
    if (head < pending.size()) {
      const uint32_t i = pending[head];
      if (removed[i] || queuedAt[i] != head++) continue;
      if (isEar(i, false))
        clip(i);
      else if (isFlat(i))
        flats.push_back(i);
      continue;
    }
    if (flatHead < flats.size()) {
      const uint32_t i = flats[flatHead++];
      if (!removed[i] && isEar(i, true)) clip(i);  // second chance: a flat/degenerate corner
      continue;
    }
    if (!clippedSinceRound) break;  // self-intersecting or otherwise hopeless: fan the rest
    clippedSinceRound = false;
    pending.clear(), flats.clear(), head = flatHead = 0;
    uint32_t i = cur;
    do enqueue(i), i = next[i];
    while (i != cur);
  }
  // The rest (a triangle, a convex remainder, or a hopeless case) as a fan around cur.
  const uint32_t a = cur;
  for (uint32_t b = next[a]; next[b] != a; b = next[b]) out.push_back({a, b, next[b]});
}

}  // namespace illum
