#include "scene/freeform_surfaces.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <deque>
#include <map>
#include <numeric>
#include <optional>
#include <string_view>
#include <unordered_map>

#include "scene/freeform_basis.h"
#include "scene/freeform_tessellation.h"
#include "scene/supported_range.h"
#include "scene/text_lexer.h"

namespace illum {

namespace {

size_t gTriangleBudget = freeform::kMaxFreeFormTriangles;  // setFreeFormTriangleBudgetForTesting
size_t gTrimWorkBudget = freeform::kMaxTrimWork;           // setFreeFormTrimWorkForTesting

using freeform::Basis;
using freeform::CurveType;
using freeform::Technique;

// The state-setting statements (§1.6, §1.10), as they stand at an element.
struct Attributes {
  bool typeSet = false, rational = false;
  CurveType type = CurveType::Bezier;
  int degree[2] = {0, 0};
  int degrees = 0;  // how many `deg` gave (0: none yet)
  std::vector<double> bmat[2];
  int step[2] = {0, 0};
  bool stepSet = false;
  Technique ctech, stech;
};

struct Piece {  // of a trimming loop: curv2 number `curve` from u0 to u1
  double u0 = 0, u1 = 0;
  int curve = -1;
};
struct LoopSpec {
  bool hole = false;
  std::vector<Piece> pieces;
};

struct Curve2 {
  bool ok = false;
  freeform::Curve2D curve;
};

struct Body {
  const RawStatement* start = nullptr;
  Attributes attributes;  // as at the opening statement
  std::vector<double> parm[2];
  bool hasParm[2] = {false, false};
  std::vector<LoopSpec> loops;
  std::vector<Vec3f> specialPoints;
  bool specialCurve = false;
};

bool toDouble(std::string_view t, double& out) {
  if (!t.empty() && t[0] == '+') t.remove_prefix(1);
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), out);
  return ec == std::errc() && end == t.data() + t.size() && std::isfinite(out);
}

// An OBJ index (1-based, or negative: relative to the `before` entries written before the
// statement) as a 0-based index below `total`, or -1.
int32_t resolveIndex(std::string_view t, uint32_t before, size_t total) {
  int64_t v = 0;
  if (t.empty() || !lex::parseInt(t, v) || v == 0) return -1;
  const int64_t i = v < 0 ? int64_t(before) + v : v - 1;
  return i >= 0 && uint64_t(i) < total ? int32_t(i) : -1;
}

class Reader {
 public:
  Reader(ObjData& obj, Diagnostics& d) : obj_(obj), diag_(d) {}

  FreeFormResult run() {
    for (const RawStatement& r : obj_.unrenderedStatements) statement(r);
    if (body_) {
      warn(*body_->start, fmt::format("'{}' without 'end' before the end of the file: ended there",
                                      body_->start->keyword));
      finish();
    }
    emitAll();
    return result_;
  }

 private:
  ObjData& obj_;
  Diagnostics& diag_;
  Attributes attr_;
  std::deque<Curve2> curves2_;  // (stable: surfaces' loops point into it until the end)
  std::optional<Body> body_;
  FreeFormResult result_;
  size_t trimWork_ = 0;  // the trimming work of the surfaces so far (kMaxTrimWork)
  // Surfaces read and checked, tessellated once the file is read (emit()).
  struct Pending {
    freeform::SurfaceSpec spec;
    const RawStatement* statement = nullptr;
    std::vector<int32_t> border;  // the v indices of its control net's outer rows and columns
  };
  std::vector<Pending> pending_;
  std::map<int32_t, double> mergeResolution_;  // mg group -> res, as the last mg gave it

  Technique res211_;  // 2.11's `res`, as a cparma

  // 2.11's 16-point Bezier (bzp) and Cardinal (cdp) patches as the 3.0 bicubic surfaces
  // §1.12 gives: `cstype bezier` or `cardinal`, `deg 3 3`, `surf 0 1 0 1` with the points'
  // rows in reverse order, `parm u 0 1`, `parm v 0 1`.
  void patch211(const RawStatement& r) {
    auto drop = [&](const std::string& why) {
      warn(r, fmt::format("2.11 '{}' patch not rendered: {}", r.keyword, why));
      ++result_.dropped;
    };
    if (r.args.size() != 16) return drop(fmt::format("it has {} vertices, not 16", r.args.size()));
    freeform::SurfaceSpec spec;
    for (int d = 0; d < 2; ++d) {
      Basis& b = spec.basis[d];
      b.type = r.keyword == "bzp" ? CurveType::Bezier : CurveType::Cardinal;
      b.degree = 3;
      b.parms = {0, 1};
      b.setStandardMatrix();
    }
    std::vector<int32_t> index;
    for (int row = 3; row >= 0; --row)
      for (int col = 0; col < 4; ++col) {
        const std::string& a = r.args[size_t(row * 4 + col)];
        const int32_t v = resolveIndex(a, r.before[0], obj_.positions.size());
        if (v < 0) return drop(fmt::format("'{}' names no vertex (v)", excerpt(a)));
        const Vec3f& p = obj_.positions[size_t(v)];
        spec.points.push_back({p.x, p.y, p.z, 1.0});
        index.push_back(v);
      }
    spec.stech = res211_;
    spec.smooth = r.state.smoothingGroup != 0;
    Pending p;
    p.spec = std::move(spec);
    p.statement = &r;
    for (int k = 0; k < 16; ++k)
      if (k / 4 == 0 || k / 4 == 3 || k % 4 == 0 || k % 4 == 3)
        p.border.push_back(index[size_t(k)]);
    pending_.push_back(std::move(p));
  }

  void emitAll();
  void emit(Pending& p, std::vector<uint32_t>* borderOut);
  void weld(const std::vector<uint32_t>& vertices, double res);

  std::string_view fileOf(const RawStatement& r) const {
    return r.loc.file < obj_.files.size() ? std::string_view(obj_.files[r.loc.file])
                                          : std::string_view();
  }
  void warn(const RawStatement& r, std::string message,
            std::string_view category = "obj-freeform") {
    diag_.warn(fileOf(r), int(r.loc.line), 0, std::move(message), category);
  }

  bool numbers(const RawStatement& r, size_t from, std::vector<double>& out) {
    out.clear();
    for (size_t i = from; i < r.args.size(); ++i) {
      double v = 0;
      if (!toDouble(r.args[i], v)) {
        warn(r, fmt::format("'{}' expects numbers, not '{}': statement ignored", r.keyword,
                            excerpt(r.args[i])));
        return false;
      }
      out.push_back(v);
    }
    return true;
  }

  Technique technique(const RawStatement& r, bool surface) {
    Technique t;
    const std::string_view kind = r.args.empty() ? std::string_view() : r.args[0];
    std::vector<double> v;
    if (!numbers(r, 1, v)) return attr(surface);
    auto need = [&](size_t n) {
      if (v.size() == n) return true;
      warn(r, fmt::format("'{} {}' expects {} value(s), not {}: statement ignored", r.keyword, kind,
                          n, v.size()));
      return false;
    };
    auto nonNegative = [&] {
      for (double x : v)
        if (x < 0) {
          warn(r, fmt::format("'{}' values must not be negative: statement ignored", r.keyword));
          return false;
        }
      return true;
    };
    if (!surface && kind == "cparm" && need(1) && nonNegative())
      t = {Technique::CParm, v[0], 0};
    else if (surface && kind == "cparma" && need(2) && nonNegative())
      t = {Technique::CParmA, v[0], v[1]};
    else if (surface && kind == "cparmb" && need(1) && nonNegative())
      t = {Technique::CParmB, v[0], 0};
    else if (kind == "cspace" && need(1) && nonNegative() && v[0] > 0)
      t = {Technique::CSpace, v[0], 0};
    else if (kind == "curv" && need(2) && nonNegative() && v[0] > 0 && v[1] > 0)
      t = {Technique::Curv, v[0], v[1]};
    else {
      if (kind != "cparm" && kind != "cparma" && kind != "cparmb" && kind != "cspace" &&
          kind != "curv")
        warn(r, fmt::format("'{}' technique '{}' is not one of {}: statement ignored", r.keyword,
                            excerpt(kind),
                            surface ? "cparma, cparmb, cspace, curv" : "cparm, cspace, curv"));
      else if (t.kind == Technique::None && (kind == "cspace" || kind == "curv"))
        warn(r, fmt::format("'{} {}' needs values above 0: statement ignored", r.keyword, kind));
      return attr(surface);
    }
    return t;
  }
  Technique attr(bool surface) const { return surface ? attr_.stech : attr_.ctech; }

  void statement(const RawStatement& r) {
    const std::string& k = r.keyword;
    if (k == "cstype") return cstype(r);
    if (k == "deg") return deg(r);
    if (k == "bmat") return bmat(r);
    if (k == "step") return step(r);
    if (k == "ctech") {
      attr_.ctech = technique(r, false);
      return;
    }
    if (k == "stech") {
      attr_.stech = technique(r, true);
      return;
    }
    if (k == "curv" || k == "curv2" || k == "surf") return open(r);
    if (k == "mg") {  // (the parser keeps the group in each element's state)
      int64_t group = 0;
      double res = 0;
      if (r.args.size() >= 2 && lex::parseInt(r.args[0], group) && group > 0 &&
          toDouble(r.args[1], res) && res > 0)
        mergeResolution_[int32_t(group)] = res;
      else if (r.args.size() == 1 && r.args[0] != "off" && r.args[0] != "0")
        warn(r, "'mg' with a group but no resolution: its surfaces are not welded (§1.9)");
      return;
    }
    if (k == "bzp" || k == "cdp") return patch211(r);
    if (k == "res") {
      // 2.11's segments per patch for the bzp and cdp after it (each 3 to 120, §1.12).
      std::vector<double> v;
      if (!numbers(r, 0, v)) return;
      if (v.size() != 2 || v[0] < 3 || v[0] > 120 || v[1] < 3 || v[1] > 120 ||
          v[0] != std::floor(v[0]) || v[1] != std::floor(v[1])) {
        warn(r, "'res' expects useg vseg, whole numbers from 3 to 120 (§1.12): ignored");
        return;
      }
      res211_ = {Technique::CParmA, v[0] / 3, v[1] / 3};  // cubic: res x degree pieces
      return;
    }
    if (k == "con") {
      warn(r, "'con' is read, but surfaces are not joined along it (§1.8)", "obj-freeform-con");
      return;
    }
    if (k == "parm" || k == "trim" || k == "hole" || k == "scrv" || k == "sp") {
      if (!body_) {
        warn(r, fmt::format("'{}' outside a curv, curv2 or surf body: ignored (§1.7)", k));
        return;
      }
      return bodyStatement(r);
    }
    if (k == "end") {
      if (!body_) {
        warn(r, "'end' without an open curv, curv2 or surf: ignored (§1.7)");
        return;
      }
      finish();
      return;
    }
  }

  void cstype(const RawStatement& r) {
    size_t i = 0;
    bool rational = false;
    if (r.args.size() == 2 && r.args[0] == "rat") rational = true, i = 1;
    if (r.args.size() != i + 1) {
      warn(r, "'cstype' expects [rat] bmatrix|bezier|bspline|cardinal|taylor: ignored");
      return;
    }
    const std::string& t = r.args[i];
    CurveType type;
    if (t == "bmatrix")
      type = CurveType::BMatrix;
    else if (t == "bezier")
      type = CurveType::Bezier;
    else if (t == "bspline")
      type = CurveType::BSpline;
    else if (t == "cardinal")
      type = CurveType::Cardinal;
    else if (t == "taylor")
      type = CurveType::Taylor;
    else {
      warn(r, fmt::format("'cstype {}' is not a free-form type (bmatrix, bezier, bspline, "
                          "cardinal, taylor): ignored",
                          excerpt(t)));
      return;
    }
    attr_.typeSet = true;
    attr_.type = type;
    attr_.rational = rational;
  }

  void deg(const RawStatement& r) {
    std::vector<double> v;
    if (!numbers(r, 0, v)) return;
    if (v.empty() || v.size() > 2) {
      warn(r, "'deg' expects degu [degv]: ignored");
      return;
    }
    for (double x : v)
      if (x != std::floor(x) || x < 1 || x > freeform::kMaxDegree) {
        warn(r, fmt::format("'deg' must be whole numbers from 1 to {} (§1.6): ignored",
                            freeform::kMaxDegree));
        return;
      }
    attr_.degree[0] = int(v[0]);
    attr_.degree[1] = v.size() > 1 ? int(v[1]) : 0;
    attr_.degrees = int(v.size());
  }

  void bmat(const RawStatement& r) {
    if (r.args.empty() || (r.args[0] != "u" && r.args[0] != "v")) {
      warn(r, "'bmat' expects u or v, then the matrix: ignored");
      return;
    }
    std::vector<double> v;
    if (!numbers(r, 1, v)) return;
    attr_.bmat[r.args[0] == "u" ? 0 : 1] = std::move(v);
  }

  void step(const RawStatement& r) {
    std::vector<double> v;
    if (!numbers(r, 0, v)) return;
    if (v.empty() || v.size() > 2 || v[0] < 1 || v[0] != std::floor(v[0]) ||
        (v.size() > 1 && (v[1] < 1 || v[1] != std::floor(v[1])))) {
      warn(r, "'step' expects whole numbers stepu [stepv] of at least 1: ignored");
      return;
    }
    attr_.step[0] = int(v[0]);
    attr_.step[1] = v.size() > 1 ? int(v[1]) : 0;
    attr_.stepSet = true;
  }

  void open(const RawStatement& r) {
    if (body_) {
      warn(*body_->start, fmt::format("'{}' has no 'end' before line {}: ended there",
                                      body_->start->keyword, r.loc.line));
      finish();
    }
    body_.emplace();
    body_->start = &r;
    body_->attributes = attr_;
  }

  void bodyStatement(const RawStatement& r) {
    Body& b = *body_;
    const std::string& k = r.keyword;
    if (k == "parm") {
      if (r.args.empty() || (r.args[0] != "u" && r.args[0] != "v")) {
        warn(r, "'parm' expects u or v, then values: ignored");
        return;
      }
      const int d = r.args[0] == "u" ? 0 : 1;
      std::vector<double> v;
      if (!numbers(r, 1, v)) return;
      b.parm[d] = std::move(v);  // the last one wins (§1.7)
      b.hasParm[d] = true;
    } else if (k == "trim" || k == "hole") {
      LoopSpec loop;
      loop.hole = k == "hole";
      if (r.args.empty() || r.args.size() % 3 != 0) {
        warn(r, fmt::format("'{}' expects triples u0 u1 curv2d: ignored", k));
        return;
      }
      for (size_t i = 0; i < r.args.size(); i += 3) {
        Piece p;
        int64_t c = 0;
        if (!toDouble(r.args[i], p.u0) || !toDouble(r.args[i + 1], p.u1) ||
            !lex::parseInt(r.args[i + 2], c) || c == 0) {
          warn(r, fmt::format("'{}' expects triples u0 u1 curv2d: ignored", k));
          return;
        }
        // Numbered among the curv2 elements, 1-based; negative counts back (§1.5, curv2).
        const int64_t index = c < 0 ? int64_t(curves2_.size()) + c : c - 1;
        if (index < 0 || index >= int64_t(curves2_.size())) {
          warn(r, fmt::format("'{}' names 2D curve {}, but {} curv2 came before it: ignored", k, c,
                              curves2_.size()));
          return;
        }
        p.curve = int(index);
        loop.pieces.push_back(p);
      }
      b.loops.push_back(std::move(loop));
    } else if (k == "scrv") {
      b.specialCurve = true;
    } else if (k == "sp") {
      for (const std::string& a : r.args) {
        const int32_t i = resolveIndex(a, r.before[3], obj_.paramVertices.size());
        if (i < 0) {
          warn(r,
               fmt::format("'sp' index '{}' names no parameter vertex (vp): ignored", excerpt(a)));
          continue;
        }
        b.specialPoints.push_back(obj_.paramVertices[size_t(i)]);
      }
    }
  }

  // The basis of direction d from the element's attributes and parms, or why there is none.
  std::string basisOf(const Body& b, int d, Basis& out) const {
    const Attributes& a = b.attributes;
    const char* dir = d == 0 ? "u" : "v";
    if (!a.typeSet) return "no 'cstype' came before it (§1.6: there is no default)";
    if (a.degrees == 0 || (d == 1 && a.degrees < 2 && a.type != CurveType::Cardinal))
      return fmt::format("no 'deg' gave its {} degree (§1.6: there is no default)", dir);
    out.type = a.type;
    // Cardinal is always cubic; any other degree is ignored (§1.6).
    out.degree = a.type == CurveType::Cardinal ? 3 : a.degree[d];
    if (a.type == CurveType::BMatrix) {
      if (!a.stepSet || a.step[d] < 1)
        return fmt::format("no 'step' gave its {} step (bmatrix needs one, §1.6)", dir);
      out.step = a.step[d];
      out.matrix = a.bmat[d];
      if (out.matrix.empty()) return fmt::format("no 'bmat {}' came before it (§1.6)", dir);
    } else {
      out.setStandardMatrix();
    }
    if (!b.hasParm[d]) return fmt::format("its body has no 'parm {}' (§1.7)", dir);
    out.parms = b.parm[d];
    return {};
  }

  void finish() {
    Body b = std::move(*body_);
    body_.reset();
    const RawStatement& r = *b.start;
    if (r.keyword == "curv") {
      warn(r, "space curves ('curv') are not rendered (§1.5)", "obj-unrendered:curv");
      return;
    }
    if (r.keyword == "curv2") return finishCurve2(b);
    finishSurface(b);
  }

  void finishCurve2(const Body& b) {
    const RawStatement& r = *b.start;
    Curve2 c;
    freeform::Curve2D& cv = c.curve;
    std::string why = basisOf(b, 0, cv.basis);
    for (const std::string& a : r.args) {
      const int32_t i = resolveIndex(a, r.before[3], obj_.paramVertices.size());
      if (i < 0 && why.empty())
        why = fmt::format("its control point '{}' names no parameter vertex (vp)", excerpt(a));
      if (i >= 0) cv.points.push_back(obj_.paramVertices[size_t(i)]);
    }
    if (why.empty() && cv.points.size() < 2) why = "it has fewer than 2 control points";
    if (why.empty()) {
      const double lo = cv.basis.domainBegin(), hi = cv.basis.domainEnd();
      why = cv.basis.check(lo, hi > lo ? hi : lo + 1);
    }
    if (why.empty() && cv.basis.controlPoints() != int(cv.points.size()))
      why = fmt::format("it has {} control points, but its degree, step and parm give {}",
                        cv.points.size(), cv.basis.controlPoints());
    cv.rational = b.attributes.rational;
    c.ok = why.empty();
    if (!c.ok)
      warn(r, fmt::format("2D curve {} (curv2) cannot be used: {}", curves2_.size() + 1, why));
    curves2_.push_back(std::move(c));  // numbered even when unusable, as written
  }

  void finishSurface(const Body& b);
};

void Reader::finishSurface(const Body& b) {
  const RawStatement& r = *b.start;
  auto drop = [&](const std::string& why) {
    warn(r, fmt::format("surface not rendered: {}", why));
    ++result_.dropped;
  };
  if (r.args.size() < 5) return drop("'surf' expects s0 s1 t0 t1 and control points");
  freeform::SurfaceSpec spec;
  double range[4];
  for (int k = 0; k < 4; ++k)
    if (!toDouble(r.args[size_t(k)], range[k]))
      return drop(fmt::format("its range value '{}' is not a number", excerpt(r.args[size_t(k)])));
  spec.range[0][0] = range[0], spec.range[0][1] = range[1];
  spec.range[1][0] = range[2], spec.range[1][1] = range[3];
  for (int d = 0; d < 2; ++d) {
    if (std::string why = basisOf(b, d, spec.basis[d]); !why.empty()) return drop(why);
    if (std::string why = spec.basis[d].check(spec.range[d][0], spec.range[d][1]); !why.empty())
      return drop(fmt::format("in {}, {}", d == 0 ? "u" : "v", why));
  }
  spec.rational = b.attributes.rational;
  // Control points v[/vt][/vn] (§1.5), resolved against the lists as they stood here.
  bool allT = true, allN = true;
  std::vector<int32_t> controlIndex;
  std::vector<Vec3f> texcoords, normals;
  for (size_t k = 4; k < r.args.size(); ++k) {
    const std::string_view tok = r.args[k];
    std::string_view parts[3];
    size_t n = 0, from = 0;
    for (size_t i = 0; i <= tok.size() && n < 3; ++i)
      if (i == tok.size() || tok[i] == '/') parts[n++] = tok.substr(from, i - from), from = i + 1;
    const int32_t v = resolveIndex(parts[0], r.before[0], obj_.positions.size());
    if (v < 0)
      return drop(fmt::format("control point '{}' names no vertex (v)", excerpt(std::string(tok))));
    controlIndex.push_back(v);
    const float w = size_t(v) < obj_.weights.size() ? obj_.weights[size_t(v)] : 1.0f;
    const Vec3f& p = obj_.positions[size_t(v)];
    spec.points.push_back({p.x, p.y, p.z, w});
    const int32_t t = n > 1 && !parts[1].empty()
                          ? resolveIndex(parts[1], r.before[1], obj_.texcoords.size())
                          : -1;
    const int32_t q =
        n > 2 && !parts[2].empty() ? resolveIndex(parts[2], r.before[2], obj_.normals.size()) : -1;
    if ((n > 1 && !parts[1].empty() && t < 0) || (n > 2 && !parts[2].empty() && q < 0))
      return drop(fmt::format("control point '{}' names a vt or vn that does not exist",
                              excerpt(std::string(tok))));
    allT = allT && t >= 0, allN = allN && q >= 0;
    if (t >= 0) texcoords.push_back(obj_.texcoords[size_t(t)]);
    if (q >= 0) normals.push_back(obj_.normals[size_t(q)]);
  }
  const int nu = spec.basis[0].controlPoints(), nv = spec.basis[1].controlPoints();
  if (size_t(nu) * size_t(nv) != spec.points.size())
    return drop(
        fmt::format("it has {} control points, but its degrees{} and parm values give "
                    "{} x {} = {} (§1.11.5)",
                    spec.points.size(), spec.basis[0].type == CurveType::BMatrix ? ", steps" : "",
                    nu, nv, size_t(nu) * size_t(nv)));
  if (spec.rational)
    for (const auto& c : spec.points)
      if (!(c[3] > 0))
        return drop("a rational surface needs weights above 0 (the 4th value of its v)");
  if (allT) spec.texcoords = std::move(texcoords);
  if (allN) spec.normals = std::move(normals);
  spec.stech = b.attributes.stech;
  spec.ctech = b.attributes.ctech;
  spec.specialPoints = b.specialPoints;
  spec.smooth = !spec.normals.empty() || r.state.smoothingGroup != 0;
  for (const LoopSpec& l : b.loops) {
    freeform::TrimLoop loop;
    loop.hole = l.hole;
    for (const Piece& p : l.pieces) {
      const Curve2& c = curves2_[size_t(p.curve)];
      if (!c.ok) return drop(fmt::format("its trimming curve {} cannot be used", p.curve + 1));
      const double lo = std::min(p.u0, p.u1), hi = std::max(p.u0, p.u1);
      if (std::string why = c.curve.basis.check(lo, hi); !why.empty())
        return drop(fmt::format("the piece {} to {} of its trimming curve {}: {}", p.u0, p.u1,
                                p.curve + 1, why));
      loop.pieces.push_back({&c.curve, p.u0, p.u1});
    }
    spec.loops.push_back(std::move(loop));
  }
  if (b.specialCurve)
    warn(r, "its special curves (scrv) are not made triangle edges (§1.7)", "obj-freeform-scrv");

  Pending p;
  p.spec = std::move(spec);
  p.statement = &r;
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i)
      if (i == 0 || j == 0 || i == nu - 1 || j == nv - 1)
        p.border.push_back(controlIndex[size_t(j) * size_t(nu) + size_t(i)]);
  pending_.push_back(std::move(p));
}

void Reader::emit(Pending& p, std::vector<uint32_t>* borderOut) {
  const RawStatement& r = *p.statement;
  freeform::SurfaceSpec& spec = p.spec;
  // The file's budget (kMaxFreeFormTriangles): what is left of it, as grid points (two
  // triangles a cell); a surface that gets less than one cell is left out.
  const size_t left = gTriangleBudget - std::min(result_.triangles, gTriangleBudget);
  if (left / 2 < 4) {
    warn(r,
         fmt::format("surface not rendered: the file's free-form surfaces before it make "
                     "{} triangles, the most illum allows them in all ({}; README, Security)",
                     result_.triangles, gTriangleBudget),
         "obj-freeform-budget");
    ++result_.dropped;
    return;
  }
  spec.maxGridPoints = left / 2;
  spec.maxTrimWork = std::max<size_t>(1, gTrimWorkBudget - std::min(trimWork_, gTrimWorkBudget));
  const freeform::Tessellation t = freeform::tessellate(spec);
  trimWork_ += t.trimWork;
  // Taylor and basis-matrix surfaces need not stay within their control points' hull.
  for (const Vec3f& q : t.positions)
    if (!withinSupportedRange(q)) {
      warn(r, fmt::format("surface not rendered: it reaches ({:g}, {:g}, {:g}), beyond the "
                          "coordinates illum renders (±{:g}, README, Security)",
                          q.x, q.y, q.z, kMaxSceneCoordinate));
      ++result_.dropped;
      return;
    }
  if (!t.failed.empty()) {
    warn(r, fmt::format("surface not rendered: {}", t.failed));
    ++result_.dropped;
    return;
  }
  for (const std::string& note : t.notes) warn(r, fmt::format("surface: {}", note));
  // Appended as triangles of the surface's state, each corner with its own vt (and vn).
  const uint32_t v0 = uint32_t(obj_.positions.size()), t0 = uint32_t(obj_.texcoords.size()),
                 n0 = uint32_t(obj_.normals.size());
  obj_.positions.insert(obj_.positions.end(), t.positions.begin(), t.positions.end());
  if (!obj_.weights.empty()) obj_.weights.resize(obj_.positions.size(), 1.0f);
  if (!obj_.vertexColors.empty()) obj_.vertexColors.resize(obj_.positions.size(), Vec3f(1.0f));
  if (!obj_.hasVertexColor.empty()) obj_.hasVertexColor.resize(obj_.positions.size(), 0);
  obj_.texcoords.insert(obj_.texcoords.end(), t.texcoords.begin(), t.texcoords.end());
  obj_.normals.insert(obj_.normals.end(), t.normals.begin(), t.normals.end());
  const bool smooth = !t.normals.empty();
  for (size_t k = 0; k < t.triangles.size(); k += 3) {
    Face f;
    f.firstCorner = uint32_t(obj_.corners.size());
    f.cornerCount = 3;
    f.hasTexcoords = true;
    f.hasNormals = smooth;
    f.state = r.state;
    f.loc = r.loc;
    for (int c = 0; c < 3; ++c) {
      const uint32_t i = t.triangles[k + size_t(c)];
      obj_.corners.push_back({int32_t(v0 + i), int32_t(t0 + i), smooth ? int32_t(n0 + i) : -1});
    }
    obj_.faces.push_back(f);
  }
  if (borderOut)
    for (uint32_t i : t.border) borderOut->push_back(v0 + i);
  ++result_.surfaces;
  result_.triangles += t.triangles.size() / 3;
}

void Reader::emitAll() {
  // Surfaces without a technique of their own that share control points on their borders (the
  // patches of one model) are cut alike, at the finest any of them needs: their shared edges
  // then have the same vertices, and no cracks open between them.
  const size_t n = pending_.size();
  std::vector<size_t> parent(n);
  std::iota(parent.begin(), parent.end(), size_t(0));
  auto root = [&](size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::unordered_map<int32_t, size_t> owner;
  for (size_t i = 0; i < n; ++i) {
    if (pending_[i].spec.stech.kind != Technique::None) continue;
    for (int32_t v : pending_[i].border) {
      const auto found = owner.try_emplace(v, i);
      if (!found.second) parent[root(i)] = root(found.first->second);
    }
  }
  std::vector<size_t> members(n, 0);
  std::vector<int> finest(n, 0);
  for (size_t i = 0; i < n; ++i)
    if (pending_[i].spec.stech.kind == Technique::None) ++members[root(i)];
  for (size_t i = 0; i < n; ++i)
    if (pending_[i].spec.stech.kind == Technique::None && members[root(i)] > 1)
      finest[root(i)] = std::max(finest[root(i)], freeform::finestPieces(pending_[i].spec));
  for (size_t i = 0; i < n; ++i)
    if (pending_[i].spec.stech.kind == Technique::None && members[root(i)] > 1)
      pending_[i].spec.uniformPieces = finest[root(i)];

  // Then welded within their merging groups (§1.9 mg): border vertices closer than the
  // group's resolution take the first one's position.
  std::map<int32_t, std::vector<uint32_t>> borders;
  for (Pending& p : pending_) {
    const int32_t group = p.statement->state.mergingGroup;
    const bool merge = group > 0 && mergeResolution_.count(group);
    emit(p, merge ? &borders[group] : nullptr);
  }
  for (const auto& [group, vertices] : borders) weld(vertices, mergeResolution_[group]);
}

void Reader::weld(const std::vector<uint32_t>& vertices, double res) {
  struct KeyHash {
    size_t operator()(const std::array<int64_t, 3>& k) const {
      return size_t(k[0] * 73856093) ^ size_t(k[1] * 19349663) ^ size_t(k[2] * 83492791);
    }
  };
  std::unordered_map<std::array<int64_t, 3>, std::vector<uint32_t>, KeyHash> cells;
  auto cellOf = [&](const Vec3f& p, std::array<int64_t, 3>& k) {
    for (int c = 0; c < 3; ++c) {
      const double x = std::floor(double(p[c]) / res);
      if (!(std::abs(x) < 1e15)) return false;
      k[size_t(c)] = int64_t(x);
    }
    return true;
  };
  for (uint32_t v : vertices) {
    Vec3f& p = obj_.positions[v];
    std::array<int64_t, 3> k;
    if (!cellOf(p, k)) continue;
    const Vec3f* nearest = nullptr;
    for (int dz = -1; dz <= 1 && !nearest; ++dz)
      for (int dy = -1; dy <= 1 && !nearest; ++dy)
        for (int dx = -1; dx <= 1 && !nearest; ++dx) {
          const auto it = cells.find({k[0] + dx, k[1] + dy, k[2] + dz});
          if (it == cells.end()) continue;
          for (uint32_t w : it->second)
            if (double(length(obj_.positions[w] - p)) <= res) {
              nearest = &obj_.positions[w];
              break;
            }
        }
    if (nearest)
      p = *nearest;
    else
      cells[k].push_back(v);
  }
}

}  // namespace

void setFreeFormTriangleBudgetForTesting(size_t triangles) { gTriangleBudget = triangles; }
void setFreeFormTrimWorkForTesting(size_t work) { gTrimWorkBudget = work; }

FreeFormResult tessellateSurfaces(ObjData& obj, Diagnostics& diagnostics) {
  bool any = false;
  for (const RawStatement& r : obj.unrenderedStatements)
    any = any || r.keyword == "surf" || r.keyword == "curv" || r.keyword == "curv2" ||
          r.keyword == "bzp" || r.keyword == "cdp";
  if (!any) return {};
  return Reader(obj, diagnostics).run();
}

}  // namespace illum
