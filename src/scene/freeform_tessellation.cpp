#include "scene/freeform_tessellation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace illum::freeform {

namespace {

// Pieces per segment and direction are capped, and so is a surface's grid, so that
// `stech cparma 1e9 1` ends with a note instead of exhausting memory.
constexpr int kMaxPieces = 256;
constexpr size_t kMaxGridPoints = size_t(1) << 20;
// Without a technique (§1.10 gives no default; the spec's RI): `curv` with a chord distance of
// 1e-3 of the control points' extent and 5 degrees between normals, at most 64 pieces.
constexpr double kDefaultRelativeDistance = 1e-3;
constexpr double kDefaultAngleDegrees = 5.0;
constexpr int kDefaultMaxPieces = 64;
// A trimming boundary cell is cut into this many sub-cells each way.
constexpr int kBoundarySplit = 8;
// Trimming is bounded too: the loops' points, a trimmed grid's cells each way, and the steps
// that find the cells a loop passes through.
constexpr size_t kMaxLoopPoints = size_t(1) << 16;
constexpr size_t kMaxTrimmedCells = 512;
constexpr size_t kMaxSpecialPoints = 256;
// At most this many segments of a direction are measured for their pieces (samples()).
constexpr size_t kMeasuredSegments = 1024;
// What measuring one trimming-curve segment counts as trimming work (SurfaceSpec::maxTrimWork).
constexpr size_t kSegmentMeasureWork = 256;
constexpr size_t kMaxBoundarySteps = size_t(1) << 24;
// The rows' index of loop edges (crossingsAt) holds at most this many entries: a loop that
// zigzags across the whole surface thousands of times is refused, not followed for minutes.
constexpr size_t kMaxRowIndexEntries = size_t(1) << 23;

struct D3 {
  double x = 0, y = 0, z = 0;
};
D3 operator+(D3 a, D3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
D3 operator-(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
D3 operator*(D3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dot(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 cross(D3 a, D3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double length(D3 a) { return std::sqrt(dot(a, a)); }
Vec3f toF(D3 a) { return Vec3f(float(a.x), float(a.y), float(a.z)); }

struct P2 {
  double u = 0, v = 0;
};

struct Sample {
  D3 p, du, dv;
  D3 normal;  // the vn interpolation Q (§1.11.6), or du x dv
  D3 texcoord;
};

class Evaluator {
 public:
  explicit Evaluator(const SurfaceSpec& s) : s_(s), countU_(s.basis[0].controlPoints()) {}

  Sample at(double u, double v) const {
    double Nu[kMaxDegree + 1], dNu[kMaxDegree + 1], Nv[kMaxDegree + 1], dNv[kMaxDegree + 1];
    const int iu = s_.basis[0].evaluate(u, Nu, dNu), iv = s_.basis[1].evaluate(v, Nv, dNv);
    const int du = s_.basis[0].degree, dv = s_.basis[1].degree;
    // Homogeneous sums (§1.11.1): P = sum w d N, W = sum w N, and their partials.
    D3 P, Pu, Pv, T, Q;
    double W = 0, Wu = 0, Wv = 0;
    for (int b = 0; b <= dv; ++b)
      for (int a = 0; a <= du; ++a) {
        const size_t idx = size_t(iu + a) + size_t(iv + b) * size_t(countU_);
        const std::array<double, 4>& c = s_.points[idx];
        const double w = s_.rational ? c[3] : 1.0;
        const double n = Nu[a] * Nv[b], nu = dNu[a] * Nv[b], nv = Nu[a] * dNv[b];
        const D3 d{c[0], c[1], c[2]};
        P = P + d * (w * n), Pu = Pu + d * (w * nu), Pv = Pv + d * (w * nv);
        W += w * n, Wu += w * nu, Wv += w * nv;
        // Texture vertices and normals are never rational (§1.11.6).
        if (!s_.texcoords.empty()) {
          const Vec3f& t = s_.texcoords[idx];
          T = T + D3{t.x, t.y, t.z} * n;
        }
        if (!s_.normals.empty()) {
          const Vec3f& q = s_.normals[idx];
          Q = Q + D3{q.x, q.y, q.z} * n;
        }
      }
    Sample out;
    if (s_.rational && W != 0) {
      out.p = P * (1.0 / W);
      out.du = (Pu - out.p * Wu) * (1.0 / W);
      out.dv = (Pv - out.p * Wv) * (1.0 / W);
    } else {
      out.p = P, out.du = Pu, out.dv = Pv;
    }
    out.normal = s_.normals.empty() ? cross(out.du, out.dv) : Q;
    // Without vt, the surface's own parameters (§1.11.6: the raw global u, v).
    out.texcoord = s_.texcoords.empty() ? D3{u, v, 0} : T;
    return out;
  }

 private:
  const SurfaceSpec& s_;
  int countU_;
};

double angleBetween(D3 a, D3 b) {
  const double la = length(a), lb = length(b);
  if (!(la > 0) || !(lb > 0)) return 0;
  return std::acos(std::clamp(dot(a, b) / (la * lb), -1.0, 1.0)) * (180.0 / 3.14159265358979324);
}

// How finely a stretch of a curve must be cut for `technique`: `point(t)` gives the
// object-space point and a normal (or tangent) at t in [0, 1] of the stretch. `res` is the
// cparm-style resolution per degree (negative: not that kind).
template <typename PointAt>
int piecesOf(const Technique& t, int degree, double cparmRes, double size, PointAt point) {
  if (t.kind == Technique::CParm || t.kind == Technique::CParmA || t.kind == Technique::CParmB)
    return int(std::clamp(std::ceil(cparmRes * degree), 1.0, double(kMaxPieces)));
  if (t.kind == Technique::CSpace) {
    double len = 0;
    D3 last = point(0.0).first;
    for (int k = 1; k <= 16; ++k) {
      const D3 p = point(k / 16.0).first;
      len += length(p - last);
      last = p;
    }
    return int(std::clamp(std::ceil(len / t.a), 1.0, double(kMaxPieces)));
  }
  const bool given = t.kind == Technique::Curv;
  const double maxDist = given ? t.a : kDefaultRelativeDistance * size;
  const double maxAngle = given ? t.b : kDefaultAngleDegrees;
  const int cap = given ? kMaxPieces : kDefaultMaxPieces;
  auto fine = [&](int n) {
    for (int k = 0; k < n; ++k) {
      const auto a = point(double(k) / n), b = point(double(k + 1) / n);
      const auto m = point((k + 0.5) / n);
      const D3 chordMid = (a.first + b.first) * 0.5;
      if (length(m.first - chordMid) > maxDist || angleBetween(a.second, b.second) > maxAngle)
        return false;
    }
    return true;
  };
  // Doubling to the first count that is fine enough, then the fewest between it and the last
  // that was not.
  int n = 1;
  while (n < cap && !fine(n)) n *= 2;
  n = std::min(n, cap);
  int lo = n / 2;  // not fine (or 0)
  while (n - lo > 1) {
    const int mid = (lo + n) / 2;
    (fine(mid) ? n : lo) = mid;
  }
  return n;
}

// The breaks of a direction's samples: the range's ends and the segment boundaries inside it.
std::vector<double> breaksOf(const Basis& b, double lo, double hi) {
  std::vector<double> out{lo};
  for (double x : b.breaksWithin(lo, hi)) out.push_back(x);
  out.push_back(hi);
  return out;
}

struct Region {
  std::vector<P2> outer;  // empty: the parameter rectangle
  std::vector<std::vector<P2>> holes;
};

class Tessellator {
 public:
  explicit Tessellator(const SurfaceSpec& s) : s_(s), eval_(s) {
    // The control points' extent, for the default chord distance.
    D3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const auto& c : s.points) {
      lo = {std::min(lo.x, c[0]), std::min(lo.y, c[1]), std::min(lo.z, c[2])};
      hi = {std::max(hi.x, c[0]), std::max(hi.y, c[1]), std::max(hi.z, c[2])};
    }
    size_ = s.points.empty() ? 1.0 : std::max(length(hi - lo), 1e-30);
  }

  // The most pieces any segment of either direction gets from the technique.
  int finest() {
    setRange();
    std::vector<double> grid[2];
    samples(grid);
    return finest_;
  }

  Tessellation run() {
    setRange();
    buildRegions();
    if (trimmed() && out_.failed.empty()) indexRows();
    if (out_.failed.empty()) {
      std::vector<double> grid[2];
      samples(grid);
      emitGrid(grid);
      if (overBudget_) {
        out_ = {};
        out_.failed =
            "its trimming loops cross its rows more often than the work illum allows the file's "
            "trimming in all (README, Security)";
      }
    }
    out_.trimWork = trimWork_;
    return std::move(out_);
  }

 private:
  const SurfaceSpec& s_;
  Evaluator eval_;
  double size_ = 1;
  double lo_[2] = {0, 0}, hi_[2] = {1, 1};
  std::vector<Region> regions_;
  std::vector<std::vector<P2>> loops_;  // every loop, for finding boundary cells
  mutable std::unordered_map<double, std::vector<std::vector<double>>> rows_;  // crossingsAt
  // The loops' edges (each loop's i-th with its (i-1)-th point, in crossingsAt's loop order)
  // by the rows they span: bucket k of rowStart_.size() - 1 holds the edges whose v range meets
  // [rowV0_ + k / rowScale_, rowV0_ + (k + 1) / rowScale_), as indices into rowEdges_.
  struct LoopEdge {
    P2 a, b;
    uint32_t loop;
  };
  std::vector<LoopEdge> rowEdges_;
  std::vector<uint32_t> rowStart_, rowEntries_;
  double rowV0_ = 0, rowScale_ = 0;
  size_t loopCount_ = 0;
  mutable size_t trimWork_ = 0;  // index entries made and visited (SurfaceSpec::maxTrimWork)
  mutable bool overBudget_ = false;
  size_t loopPoints_ = 0;
  int finest_ = 1;

  void setRange() {
    for (int d = 0; d < 2; ++d) {
      lo_[d] = std::min(s_.range[d][0], s_.range[d][1]);
      hi_[d] = std::max(s_.range[d][0], s_.range[d][1]);
    }
  }
  Tessellation out_;

  // Surface point and normal at (u, v), for the techniques.
  std::pair<D3, D3> pointAt(double u, double v) const {
    const Sample s = eval_.at(u, v);
    return {s.p, cross(s.du, s.dv)};
  }

  // ---- trimming loops (§1.7): polylines in parameter space ----
  P2 curvePoint(const Curve2D& c, double t) const {
    double N[kMaxDegree + 1], dN[kMaxDegree + 1];
    const int first = c.basis.evaluate(t, N, dN);
    double u = 0, v = 0, w = 0;
    for (int m = 0; m <= c.basis.degree; ++m) {
      const Vec3f& p = c.points[size_t(first + m)];
      const double wm = c.rational ? p.z : 1.0;  // the vp's third value is its weight
      u += wm * N[m] * p.x, v += wm * N[m] * p.y, w += wm * N[m];
    }
    if (c.rational && w != 0) u /= w, v /= w;
    return {u, v};
  }

  void buildRegions() {
    for (const TrimLoop& loop : s_.loops) {
      std::vector<P2> poly;
      for (const TrimLoop::Piece& piece : loop.pieces) {
        const Curve2D& c = *piece.curve;
        std::vector<double> br =
            breaksOf(c.basis, std::min(piece.u0, piece.u1), std::max(piece.u0, piece.u1));
        if (piece.u0 > piece.u1) std::reverse(br.begin(), br.end());  // traversed backwards
        for (size_t k = 0; k + 1 < br.size(); ++k) {
          const double a = br[k], b = br[k + 1];
          auto at = [&](double t) {
            const P2 q = curvePoint(c, a + (b - a) * t);
            const Sample s =
                eval_.at(std::clamp(q.u, lo_[0], hi_[0]), std::clamp(q.v, lo_[1], hi_[1]));
            const P2 q2 = curvePoint(c, a + (b - a) * std::min(1.0, t + 1e-4));
            return std::pair<D3, D3>{s.p, D3{q2.u - q.u, q2.v - q.v, 0}};
          };
          // A line in parameter space is exact as one piece without a technique.
          const int n = s_.ctech.kind == Technique::None && c.basis.degree == 1 && !c.rational
                            ? 1
                            : piecesOf(s_.ctech, c.basis.degree, s_.ctech.a, size_, at);
          // (Measuring a segment costs about this much trimming work: many surfaces trimmed
          // by one curve of 200,000 segments took seconds each.)
          trimWork_ += kSegmentMeasureWork + size_t(n);
          if (trimWork_ > maxTrimWork()) {
            out_.failed =
                "its trimming curves need more work than illum allows the file's "
                "trimming in all (README, Security)";
            return;
          }
          for (int j = poly.empty() ? 0 : 1; j <= n; ++j) {
            const P2 q = curvePoint(c, a + (b - a) * (double(j) / n));
            if (!poly.empty() && j == 0) continue;
            poly.push_back(q);
          }
        }
      }
      loopPoints_ += poly.size();
      if (loopPoints_ > kMaxLoopPoints) {
        out_.failed = fmt::format(
            "its trimming loops need more than {} points (a finer ctech than illum takes)",
            kMaxLoopPoints);
        return;
      }
      if (poly.size() < 3) {
        out_.notes.push_back("a trimming loop with fewer than three points is ignored");
        continue;
      }
      const P2 a = poly.front(), b = poly.back();
      const double scale = std::max(hi_[0] - lo_[0], hi_[1] - lo_[1]);
      if (std::hypot(a.u - b.u, a.v - b.v) > 1e-3 * scale)
        out_.notes.push_back(fmt::format(
            "a trimming loop does not close (its ends are {:.3g} apart in parameter space); "
            "closed with a straight line",
            std::hypot(a.u - b.u, a.v - b.v)));
      loops_.push_back(poly);
      // A trim starts a region, a hole belongs to the nearest trim before it (or, with none,
      // to the whole parameter rectangle) (§1.7).
      if (!loop.hole || regions_.empty()) regions_.emplace_back();
      if (loop.hole)
        regions_.back().holes.push_back(std::move(poly));
      else
        regions_.back().outer = std::move(poly);
    }
  }

  bool trimmed() const { return !regions_.empty(); }

  // Whether p is kept: inside some region's outer loop and none of its holes. The even-odd
  // test is made against the sorted crossings of the loops with p's row (v), worked out once
  // per row: the grid asks for many points on few rows, and loops may have many points.
  bool kept(P2 p) const {
    const std::vector<std::vector<double>>& row = crossingsAt(p.v);
    auto inside = [&](size_t loop) {
      const std::vector<double>& x = row[loop];
      return (std::upper_bound(x.begin(), x.end(), p.u) - x.begin()) % 2 == 1;
    };
    size_t loop = 0;
    for (const Region& r : regions_) {
      const bool out = !r.outer.empty() && !inside(loop);
      loop += r.outer.empty() ? 0 : 1;
      bool inHole = false;
      for (size_t h = 0; h < r.holes.size(); ++h) inHole = inHole || inside(loop + h);
      loop += r.holes.size();
      if (!out && !inHole) return true;
    }
    return false;
  }

  // Per loop (regions' outer loops and holes in order), the u of its edges' crossings with
  // the row at v, sorted (each edge half-open in v, so that a vertex on the row counts once).
  // Only the edges of v's bucket are tested (a row of a long but tame loop meets a few).
  const std::vector<std::vector<double>>& crossingsAt(double v) const {
    const auto found = rows_.try_emplace(v);
    std::vector<std::vector<double>>& row = found.first->second;
    if (!found.second) return row;
    row.resize(loopCount_);
    if (overBudget_ || rowStart_.size() < 2) return row;
    const size_t buckets = rowStart_.size() - 1;
    const double at = std::floor((v - rowV0_) * rowScale_);
    if (!(at >= 0) || at >= double(buckets)) return row;  // outside every edge's v range
    const size_t k = size_t(at);
    for (uint32_t e = rowStart_[k]; e < rowStart_[k + 1]; ++e) {
      const LoopEdge& edge = rowEdges_[rowEntries_[e]];
      const P2 a = edge.a, b = edge.b;
      if ((a.v > v) != (b.v > v))
        row[edge.loop].push_back((b.u - a.u) * (v - a.v) / (b.v - a.v) + a.u);
    }
    trimWork_ += rowStart_[k + 1] - rowStart_[k];
    if (trimWork_ > maxTrimWork()) overBudget_ = true;
    for (auto& x : row) std::sort(x.begin(), x.end());
    return row;
  }

  size_t maxTrimWork() const { return s_.maxTrimWork > 0 ? s_.maxTrimWork : kMaxTrimWork; }

  // Builds the rows' index of the loops' edges (a counting sort into buckets over v).
  void indexRows() {
    std::vector<const std::vector<P2>*> ordered;  // crossingsAt's loop order
    for (const Region& r : regions_) {
      if (!r.outer.empty()) ordered.push_back(&r.outer);
      for (const auto& h : r.holes) ordered.push_back(&h);
    }
    loopCount_ = ordered.size();
    double v0 = INFINITY, v1 = -INFINITY;
    for (uint32_t l = 0; l < ordered.size(); ++l) {
      const std::vector<P2>& loop = *ordered[l];
      for (size_t i = 0, j = loop.size() - 1; i < loop.size(); j = i++) {
        if (loop[i].v == loop[j].v) continue;  // along the row: never crosses it
        rowEdges_.push_back({loop[i], loop[j], l});
        v0 = std::min({v0, loop[i].v, loop[j].v});
        v1 = std::max({v1, loop[i].v, loop[j].v});
      }
    }
    if (rowEdges_.empty()) return;
    const size_t buckets = std::clamp<size_t>(rowEdges_.size(), 64, 4096);
    rowV0_ = v0;
    rowScale_ = double(buckets) / (v1 - v0);
    if (!std::isfinite(rowScale_) || !(rowScale_ > 0)) rowScale_ = 0;
    auto bucketOf = [&](double v) {
      const double at = std::floor((v - rowV0_) * rowScale_);
      return size_t(std::clamp(at, 0.0, double(buckets - 1)));
    };
    rowStart_.assign(buckets + 1, 0);
    size_t entries = 0;
    for (const LoopEdge& e : rowEdges_) {
      const size_t b0 = bucketOf(std::min(e.a.v, e.b.v)), b1 = bucketOf(std::max(e.a.v, e.b.v));
      entries += b1 - b0 + 1;
      for (size_t b = b0; b <= b1 && entries <= kMaxRowIndexEntries; ++b) ++rowStart_[b + 1];
    }
    trimWork_ += entries;
    if (entries > kMaxRowIndexEntries || trimWork_ > maxTrimWork()) {
      out_.failed = fmt::format(
          "its trimming loops cross its rows too often (over {} edge entries; README, Security)",
          std::min(entries, kMaxRowIndexEntries));
      return;
    }
    for (size_t b = 0; b < buckets; ++b) rowStart_[b + 1] += rowStart_[b];
    rowEntries_.resize(entries);
    std::vector<uint32_t> fill(rowStart_.begin(), rowStart_.end() - 1);
    for (uint32_t i = 0; i < rowEdges_.size(); ++i) {
      const LoopEdge& e = rowEdges_[i];
      const size_t b0 = bucketOf(std::min(e.a.v, e.b.v)), b1 = bucketOf(std::max(e.a.v, e.b.v));
      for (size_t b = b0; b <= b1; ++b) rowEntries_[fill[b]++] = i;
    }
  }

  // ---- the sample grid ----
  void samples(std::vector<double> grid[2]) {
    std::vector<double> br[2] = {breaksOf(s_.basis[0], lo_[0], hi_[0]),
                                 breaksOf(s_.basis[1], lo_[1], hi_[1])};
    // The iso-lines a direction's segments are measured along: the other direction's breaks
    // and the middles between them, at most kProbes of them spread over the range (a surface
    // of a thousand segments each way is not measured a million times).
    constexpr size_t kProbes = 9;
    std::vector<double> probes[2];
    for (int d = 0; d < 2; ++d) {
      std::vector<double> all;
      for (size_t j = 0; j < br[d].size(); ++j) {
        all.push_back(br[d][j]);
        if (j + 1 < br[d].size()) all.push_back(0.5 * (br[d][j] + br[d][j + 1]));
      }
      for (size_t k = 0; k < std::min(kProbes, all.size()); ++k)
        probes[d].push_back(all[k * (all.size() - 1) / std::max<size_t>(1, kProbes - 1)]);
      if (all.size() <= kProbes) probes[d] = all;
    }
    std::vector<int> pieces[2];
    bool capped = false;
    for (int d = 0; d < 2; ++d) {
      const int other = 1 - d;
      const double res =
          s_.stech.kind == Technique::CParmA ? (d == 0 ? s_.stech.a : s_.stech.b) : s_.stech.a;
      // A surface of very many segments has every kMeasured-th measured, the ones between
      // taking the last measured count (600,000 segments measured one by one took minutes).
      const size_t segments = br[d].size() - 1;
      const size_t stride = (segments + kMeasuredSegments - 1) / kMeasuredSegments;
      int measured = 1;
      for (size_t k = 0; k + 1 < br[d].size(); ++k) {
        const double a = br[d][k], b = br[d][k + 1];
        const bool measure = k % stride == 0;
        int n = measure ? 1 : measured;
        // The finest any iso-line across the other direction needs (its breaks and middles).
        for (size_t p = 0; measure && p < probes[other].size(); ++p) {
          const double c = probes[other][p];
          auto at = [&](double t) {
            const double x = a + (b - a) * t;
            return d == 0 ? pointAt(x, c) : pointAt(c, x);
          };
          n = std::max(n, piecesOf(s_.stech, s_.basis[d].degree, res, size_, at));
          if (s_.stech.kind == Technique::CParmA || s_.stech.kind == Technique::CParmB) break;
        }
        measured = n;
        if (s_.uniformPieces > 0) n = std::min(s_.uniformPieces, kMaxPieces);
        finest_ = std::max(finest_, n);
        if (n == kMaxPieces && !capped) {
          capped = true;
          out_.notes.push_back(
              fmt::format("its technique asks for more than {} pieces per segment: {} used",
                          kMaxPieces, kMaxPieces));
        }
        pieces[d].push_back(n);
      }
    }
    auto count = [&](int d) {
      size_t c = 1;
      for (int n : pieces[d]) c += size_t(n);
      return c;
    };
    const bool shared = s_.maxGridPoints > 0 && s_.maxGridPoints < kMaxGridPoints;
    const size_t maxPoints = shared ? s_.maxGridPoints : kMaxGridPoints;
    if (count(0) * count(1) > maxPoints) {
      const double f = std::sqrt(double(count(0) * count(1)) / double(maxPoints));
      for (auto& p : pieces)
        for (int& n : p) n = std::max(1, int(std::floor(n / f)));
      out_.notes.push_back(
          shared ? fmt::format("coarsened {:.3g} times: the file's free-form surfaces reach "
                               "the triangles illum allows them in all (README, Security)",
                               f)
                 : fmt::format("its technique asks for more than {} grid points: coarsened {:.3g} "
                               "times",
                               kMaxGridPoints, f));
    }
    for (int d = 0; d < 2; ++d) {
      for (size_t k = 0; k + 1 < br[d].size(); ++k)
        for (int j = 0; j < pieces[d][k]; ++j)
          grid[d].push_back(br[d][k] + (br[d][k + 1] - br[d][k]) * (double(j) / pieces[d][k]));
      grid[d].push_back(br[d].back());
    }
    // One piece a segment can still exceed the cap (a surface of a million knots): then only
    // one grid line in k is kept along the longer direction (then the other), the ends
    // included, and the surface is sampled between its knots there.
    for (int pass = 0; pass < 2 && grid[0].size() * grid[1].size() > maxPoints; ++pass) {
      const int d = grid[0].size() >= grid[1].size() ? 0 : 1;
      const size_t k =
          (grid[0].size() * grid[1].size() + maxPoints - 1) / maxPoints + (pass == 1 ? 1 : 0);
      std::vector<double>& g = grid[d];
      std::vector<double> fewer;
      for (size_t i = 0; i + 1 < g.size(); i += k) fewer.push_back(g[i]);
      fewer.push_back(g.back());
      g = std::move(fewer);
      out_.notes.push_back(fmt::format(
          "its segments alone make more than {} grid points: one {} grid line in {} is kept",
          maxPoints, d == 0 ? "u" : "v", k));
    }
    if (trimmed()) refineForTrimming(grid);
    // Special points become grid vertices (§1.7 sp, §1.11.8): each adds a grid line each way,
    // so at most kMaxSpecialPoints of them, within the grid's cap (20,000 made 23 GB).
    size_t madeVertices = 0;
    for (const Vec3f& sp : s_.specialPoints) {
      if (madeVertices == kMaxSpecialPoints ||
          (grid[0].size() + 1) * (grid[1].size() + 1) > maxPoints)
        break;
      ++madeVertices;
      const double c[2] = {sp.x, sp.y};
      for (int d = 0; d < 2; ++d)
        if (c[d] > lo_[d] && c[d] < hi_[d]) grid[d].push_back(c[d]);
    }
    if (madeVertices < s_.specialPoints.size())
      out_.notes.push_back(fmt::format(
          "only {} of its {} special points (sp) are made vertices (at most {} a surface, "
          "within its grid's limit)",
          madeVertices, s_.specialPoints.size(), kMaxSpecialPoints));
    for (int d = 0; d < 2; ++d) {
      std::sort(grid[d].begin(), grid[d].end());
      grid[d].erase(std::unique(grid[d].begin(), grid[d].end()), grid[d].end());
    }
  }

  // A trimmed surface's grid has at least kTrimCells cells each way (the boundary cells are cut
  // eightfold again), and grid lines along the loops' edges that run along a parameter axis
  // (when there are few): such loops are then followed exactly.
  void refineForTrimming(std::vector<double> grid[2]) const {
    constexpr size_t kTrimCells = 32, kFewCoordinates = 64;
    for (int d = 0; d < 2; ++d) {
      std::vector<double> g = grid[d];
      const size_t cells = g.size() - 1;
      if (cells < kTrimCells) {
        const size_t k = (kTrimCells + cells - 1) / cells;
        g.clear();
        for (size_t i = 0; i < cells; ++i)
          for (size_t j = 0; j < k; ++j)
            g.push_back(grid[d][i] + (grid[d][i + 1] - grid[d][i]) * (double(j) / double(k)));
        g.push_back(grid[d].back());
      }
      std::vector<double> own;  // the coordinates of loop edges along the other axis
      for (const auto& loop : loops_)
        for (size_t k = 0; k < loop.size(); ++k) {
          const P2 a = loop[k], b = loop[(k + 1) % loop.size()];
          const double c = d == 0 ? a.u : a.v;
          if ((d == 0 ? a.u == b.u : a.v == b.v) && c > lo_[d] && c < hi_[d]) own.push_back(c);
        }
      std::sort(own.begin(), own.end());
      own.erase(std::unique(own.begin(), own.end()), own.end());
      if (own.size() <= kFewCoordinates) g.insert(g.end(), own.begin(), own.end());
      std::sort(g.begin(), g.end());
      g.erase(std::unique(g.begin(), g.end()), g.end());
      if (g.size() - 1 > kMaxTrimmedCells) {  // every k-th line, the ends kept
        const size_t k = (g.size() - 1 + kMaxTrimmedCells - 1) / kMaxTrimmedCells;
        std::vector<double> fewer;
        for (size_t i = 0; i < g.size() - 1; i += k) fewer.push_back(g[i]);
        fewer.push_back(g.back());
        g = std::move(fewer);
      }
      grid[d] = std::move(g);
    }
  }

  uint32_t addVertex(const Sample& s) {
    out_.positions.push_back(toF(s.p));
    out_.texcoords.push_back(toF(s.texcoord));
    if (s_.smooth) {
      const double l = length(s.normal);
      out_.normals.push_back(l > 0 ? toF(s.normal * (1.0 / l)) : Vec3f(0.0f));
    }
    return uint32_t(out_.positions.size() - 1);
  }

  void triangle(uint32_t a, uint32_t b, uint32_t c) {
    const Vec3f &pa = out_.positions[a], &pb = out_.positions[b], &pc = out_.positions[c];
    if (pa == pb || pb == pc || pa == pc) return;  // collapsed (a pole, a degenerate edge)
    out_.triangles.insert(out_.triangles.end(), {a, b, c});
  }

  void emitGrid(const std::vector<double> grid[2]) {
    const size_t nu = grid[0].size(), nv = grid[1].size();
    std::vector<uint32_t> index(nu * nv);
    std::vector<uint8_t> in(nu * nv, 1);
    for (size_t j = 0; j < nv; ++j)
      for (size_t i = 0; i < nu; ++i) {
        const Sample s = eval_.at(grid[0][i], grid[1][j]);
        index[j * nu + i] = addVertex(s);
        if (i == 0 || j == 0 || i + 1 == nu || j + 1 == nv)
          out_.border.push_back(index[j * nu + i]);
        if (trimmed()) in[j * nu + i] = kept({grid[0][i], grid[1][j]});
      }
    // Degenerate normals (a pole of a sphere) take their neighbours' average.
    if (s_.smooth)
      for (size_t j = 0; j < nv; ++j)
        for (size_t i = 0; i < nu; ++i) {
          Vec3f& n = out_.normals[index[j * nu + i]];
          if (n != Vec3f(0.0f)) continue;
          Vec3f sum(0.0f);
          for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di) {
              const long ii = long(i) + di, jj = long(j) + dj;
              if (ii < 0 || jj < 0 || ii >= long(nu) || jj >= long(nv)) continue;
              sum = sum + out_.normals[index[size_t(jj) * nu + size_t(ii)]];
            }
          const float l = illum::length(sum);
          if (l > 0) n = sum * (1.0f / l);
        }
    // Cells that a loop passes through are cut finer (boundary cells).
    std::vector<uint8_t> boundary;
    if (trimmed()) {
      boundary.assign((nu - 1) * (nv - 1), 0);
      auto cellOf = [&](int d, double x) {
        const auto& g = grid[d];
        const long k = long(std::upper_bound(g.begin(), g.end(), x) - g.begin()) - 1;
        return size_t(std::clamp(k, 0L, long(g.size()) - 2));
      };
      double minCell = 1e300;
      for (int d = 0; d < 2; ++d)
        for (size_t k = 0; k + 1 < grid[d].size(); ++k)
          minCell = std::min(minCell, grid[d][k + 1] - grid[d][k]);
      // (The steps count as trimming work: the file's budget bounds them over all surfaces.)
      const size_t allowed =
          std::min(kMaxBoundarySteps, maxTrimWork() - std::min(trimWork_, maxTrimWork()));
      size_t budget = allowed;
      for (const auto& loop : loops_)
        for (size_t k = 0; k < loop.size(); ++k) {
          const P2 a = loop[k], b = loop[(k + 1) % loop.size()];
          const double len = std::hypot(b.u - a.u, b.v - a.v);
          int steps = int(std::clamp(std::ceil(2 * len / minCell), 1.0, 4096.0));
          if (size_t(steps) > budget) overBudget_ = true;  // cells would be missed: it fails
          steps = int(std::min<size_t>(size_t(steps), std::max<size_t>(budget, 1)));
          budget -= std::min(budget, size_t(steps));
          for (int s = 0; s <= steps; ++s) {
            const double t = double(s) / steps;
            const double u = a.u + (b.u - a.u) * t, v = a.v + (b.v - a.v) * t;
            if (u < lo_[0] || u > hi_[0] || v < lo_[1] || v > hi_[1]) continue;
            boundary[cellOf(1, v) * (nu - 1) + cellOf(0, u)] = 1;
          }
        }
      trimWork_ += allowed - budget;
    }
    for (size_t j = 0; j + 1 < nv; ++j)
      for (size_t i = 0; i + 1 < nu; ++i) {
        const size_t c00 = j * nu + i, c10 = c00 + 1, c01 = c00 + nu, c11 = c01 + 1;
        if (trimmed()) {
          if (boundary[j * (nu - 1) + i]) {
            splitCell(grid, i, j, index);
            continue;
          }
          const P2 mid{0.5 * (grid[0][i] + grid[0][i + 1]), 0.5 * (grid[1][j] + grid[1][j + 1])};
          if (!kept(mid)) continue;
        }
        // Counter-clockwise in (u, v): the front is du x dv (§1.11.1).
        triangle(index[c00], index[c10], index[c11]);
        triangle(index[c00], index[c11], index[c01]);
      }
  }

  // A boundary cell as kBoundarySplit^2 sub-cells, bilinear between its corners (so that its
  // edges stay the straight edges its neighbours have), each sub-triangle kept where its
  // centroid is inside the trimmed region.
  void splitCell(const std::vector<double> grid[2], size_t i, size_t j,
                 const std::vector<uint32_t>& index) {
    const size_t nu = grid[0].size();
    const uint32_t corner[4] = {index[j * nu + i], index[j * nu + i + 1], index[(j + 1) * nu + i],
                                index[(j + 1) * nu + i + 1]};
    constexpr int S = kBoundarySplit;
    uint32_t local[S + 1][S + 1];
    auto lerp = [](const Vec3f& a, const Vec3f& b, float t) { return a * (1.0f - t) + b * t; };
    for (int b = 0; b <= S; ++b)
      for (int a = 0; a <= S; ++a) {
        if ((a == 0 || a == S) && (b == 0 || b == S)) {
          local[b][a] = corner[(b == S ? 2 : 0) + (a == S ? 1 : 0)];
          continue;
        }
        const float s = float(a) / S, t = float(b) / S;
        auto bilinear = [&](const std::vector<Vec3f>& v) {
          return lerp(lerp(v[corner[0]], v[corner[1]], s), lerp(v[corner[2]], v[corner[3]], s), t);
        };
        out_.positions.push_back(bilinear(out_.positions));
        out_.texcoords.push_back(bilinear(out_.texcoords));
        if (s_.smooth) {
          const Vec3f n = bilinear(out_.normals);
          const float l = illum::length(n);
          out_.normals.push_back(l > 0 ? n * (1.0f / l) : n);
        }
        local[b][a] = uint32_t(out_.positions.size() - 1);
      }
    const double u0 = grid[0][i], u1 = grid[0][i + 1], v0 = grid[1][j], v1 = grid[1][j + 1];
    auto param = [&](double a, double b) {
      return P2{u0 + (u1 - u0) * a / S, v0 + (v1 - v0) * b / S};
    };
    for (int b = 0; b < S; ++b)
      for (int a = 0; a < S; ++a) {
        if (kept(param(a + 2.0 / 3.0, b + 1.0 / 3.0)))
          triangle(local[b][a], local[b][a + 1], local[b + 1][a + 1]);
        if (kept(param(a + 1.0 / 3.0, b + 2.0 / 3.0)))
          triangle(local[b][a], local[b + 1][a + 1], local[b + 1][a]);
      }
  }
};

}  // namespace

Tessellation tessellate(const SurfaceSpec& spec) { return Tessellator(spec).run(); }

int finestPieces(const SurfaceSpec& spec) { return Tessellator(spec).finest(); }

}  // namespace illum::freeform
