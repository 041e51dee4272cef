// The OBJ reader's chunk parser: one chunk of the text into its own lists (obj_parser_internal.h).
// Speed: plain `v`/`vt`/`vn`/`vp`/`f` lines take a fast path that declines to the general one on
// anything unusual; the first chunk's lists are sized for the whole file and ask for huge pages.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <unordered_set>

#include "core/diagnostics.h"
#include "core/mapped_file.h"
#include "scene/obj_parser_internal.h"
#include "scene/supported_range.h"
#include "scene/text_lexer.h"

namespace illum::objparse {
namespace {

ElementState inheritState() {
  ElementState s;
  s.material = s.smoothingGroup = s.groupSet = s.object = s.mergingGroup = s.lod = kInherit;
  return s;
}

bool isFreeForm(std::string_view k) {
  static const char* const kw[] = {"cstype", "deg",   "bmat", "step", "curv", "curv2", "surf",
                                   "parm",   "trim",  "hole", "scrv", "sp",   "end",   "con",
                                   "ctech",  "stech", "bsp",  "bzp",  "cdc",  "cdp",   "res"};
  for (const char* s : kw)
    if (k == s) return true;
  return false;
}

class ChunkParser {
 public:
  // callsExpanded: the text went through CallExpander, so `call` statements were executed.
  ChunkParser(const char* textBegin, const char* textEnd, Chunk& c, bool callsExpanded)
      : textBegin_(textBegin), textEnd_(textEnd), c_(c), callsExpanded_(callsExpanded) {}

  void run() {
    // The first chunk knows the file-start state; later ones leave unset state to the merge.
    const bool firstChunk = c_.begin == textBegin_;
    c_.state = firstChunk ? ElementState{} : inheritState();
    // The first chunk's lists become the result, so they are sized for the whole file.
    reserveFromSample(c_.begin, firstChunk ? textEnd_ : c_.end);
    const char* p = c_.begin;
    uint32_t line = 1;
    const char* released = c_.begin;  // text before this was dropped (releaseText)
    const char* mapped = c_.begin;    // text before this was mapped in (releaseText)
    if (c_.releaseText) mapped = mapText(mapped);
    while (p < c_.end) {
      if (c_.releaseText && size_t(p - released) >= kReleaseStep) {
        released = MappedFile::drop(released, p);
        mapped = mapText(mapped);
      }
      if (const char* next = fastStatement(p, line)) {
        p = next;
        ++line;
        continue;
      }
      uint32_t physical = 1;
      bool unterminated = false;
      const char* le = lex::logicalLineEnd(p, c_.end, physical, unterminated);
      if (unterminated) {
        auto pos = lex::locate(textBegin_, p, line, le);
        warn(pos.line, pos.column, "line continuation '\\' at end of file", "obj-syntax");
      }
      if (const char* swallowed = lex::continuedCommentLine(p, le, physical))
        warn(line + uint32_t(std::count(p, swallowed, '\n')), 1, lex::kContinuedComment,
             "obj-comment-continued");
      statement(p, le, line);
      line += physical;
      p = le < c_.end ? le + 1 : c_.end;
    }
    c_.lineCount = line - 1;
    if (c_.releaseText) MappedFile::drop(released, c_.end);
  }

 private:
  static constexpr size_t kReleaseStep = size_t(4) << 20;

  // A file mapping's text is mapped in a stretch ahead of the parse and dropped behind it
  // (MappedFile::mapIn, MappedFile::drop), so that only about two steps of it are resident at a
  // time, not the whole file. Returns the end of what is mapped: kReleaseStep past `from`, at
  // most the chunk's end.
  const char* mapText(const char* from) const {
    if (from >= c_.end) return from;
    const char* to = size_t(c_.end - from) > kReleaseStep ? from + kReleaseStep : c_.end;
    MappedFile::mapIn(from, to);
    return to;
  }

  const char* textBegin_;
  const char* textEnd_;
  Chunk& c_;
  bool callsExpanded_;

  // Reserves the large lists from statement counts in a few sampled windows, so growth does
  // not copy (reserve only takes address space; pages are touched when written).
  void reserveFromSample(const char* begin, const char* end) {
    size_t bytes = size_t(end - begin);
    if (bytes < 4096) return;
    const size_t kWindows = 16, kWindow = 4096;
    size_t sampled = 0, nv = 0, nvt = 0, nvn = 0, nf = 0, nc = 0;
    for (size_t w = 0; w < kWindows; ++w) {
      const char* p = begin + (bytes - std::min(bytes, kWindow)) * w / (kWindows - 1);
      const char* e = std::min(end, p + kWindow);
      while (p < e && p > begin && p[-1] != '\n') ++p;
      sampled += size_t(e - p);
      while (p < e) {
        const char* nl = static_cast<const char*>(std::memchr(p, '\n', size_t(e - p)));
        const char* le = nl ? nl : e;
        if (le - p > 2 && p[0] == 'v' && p[1] == ' ')
          ++nv;
        else if (le - p > 2 && p[0] == 'v' && p[1] == 't')
          ++nvt;
        else if (le - p > 2 && p[0] == 'v' && p[1] == 'n')
          ++nvn;
        else if (le - p > 2 && p[0] == 'f' && p[1] == ' ') {
          ++nf;
          for (const char* q = p + 1; q < le; ++q) nc += q[-1] == ' ' && q[0] != ' ';
        }
        p = le + 1;
      }
    }
    if (!sampled) return;
    auto scale = [&](size_t n) {
      return size_t(double(n) * double(bytes) / double(sampled) * 1.25) + 64;
    };
    reserveHuge(c_.positions, scale(nv));
    reserveHuge(c_.weights, scale(nv));
    reserveHuge(c_.hasColor, scale(nv));
    reserveHuge(c_.texcoords, scale(nvt));
    reserveHuge(c_.normals, scale(nvn));
    if (c_.countFaces) {  // faces are counted: only the bitmap of used positions grows
      c_.countedUsed.reserve(scale(nv) / 64 + 1);
      // (and the counted triangles' corners, when they are kept: 3 per face, most often)
      if (c_.recordTriangles) reserveHuge(c_.countedCorners, 3 * scale(nf));
      return;
    }
    reserveHuge(c_.faces, scale(nf));
    reserveHuge(c_.corners, scale(nc));
  }
  // ---- fast paths ----------------------------------------------------------------------------
  // `v`, `vt`, `vn`, `vp` and `f` in their plain form (keyword at the line start, plain values,
  // nothing else on the line) are read straight from the buffer. Anything unusual -- comments,
  // continuations, signs, NaN, relative or zero indices, wrong counts, mixed corner forms --
  // declines without side effects, and the general path below re-reads the statement and gives
  // the diagnostics. Returns the start of the next line, or nullptr to decline.
  const char* fastStatement(const char* p, uint32_t line) {
    const char* e = c_.end;
    if (e - p < 3) return nullptr;
    const bool blank1 = lex::isInlineSpace(p[1]);
    if (p[0] == 'f' && blank1) return fastFace(p + 2, e, line);
    if (p[0] != 'v') return nullptr;
    if (blank1) return fastVertex(p + 2, e);
    if (!lex::isInlineSpace(p[2])) return nullptr;
    switch (p[1]) {
      case 't':
        return fastVector(p + 3, e, c_.texcoords, 1, 0.0f);
      case 'n':
        return fastVector(p + 3, e, c_.normals, 3, 0.0f);
      case 'p':
        return fastVector(p + 3, e, c_.params, 1, 1.0f);
      default:
        return nullptr;
    }
  }

  const char* fastVertex(const char* p, const char* e) {
    float v[3];
    int n;
    const char* next = lex::plainFloats(p, e, v, 3, n);
    if (!next || n != 3 || !withinSupportedRange({v[0], v[1], v[2]})) return nullptr;
    addVertex({v[0], v[1], v[2]}, 1.0f, nullptr);
    return next;
  }

  // Same defaults as vector3(); only counts that need no warning are taken.
  const char* fastVector(const char* p, const char* e, std::vector<Vec3f>& out, int required,
                         float lastDefault) {
    float v[3] = {0, 0, lastDefault};
    int n;
    const char* next = lex::plainFloats(p, e, v, 3, n);
    if (!next || n < required || n == 0) return nullptr;
    out.push_back({v[0], v[1], v[2]});
    return next;
  }

  // A positive index (lex::indexDigits), stored 0-based.
  [[gnu::always_inline]] static bool plainIndex(const char*& q, const char* e, int32_t& out) {
    uint32_t value;
    if (!lex::indexDigits(q, e, value) || value == 0) return false;
    out = int32_t(value - 1);
    return true;
  }

  // After a corner's position index at q: nothing, `/vt`, `//vn` or `/vt/vn` (positive indices).
  // A '/' needs an index or the second '/' after it, also where the statement ends: `3/` is
  // malformed with LF, CRLF or a trailing comment alike (§1.5 index forms, §6.1 item 12).
  [[gnu::always_inline]] static bool slashIndices(const char*& q, const char* e, Corner& c) {
    if (q == e || *q != '/') return true;
    if (++q == e) return false;
    if (*q != '/' && !plainIndex(q, e, c.vt)) return false;
    if (q == e || *q != '/') return true;
    ++q;
    return plainIndex(q, e, c.vn);
  }

  // `f` with at least 3 corners that all have the same form (v, v/vt, v//vn, v/vt/vn).
  const char* fastFace(const char* q, const char* e, uint32_t line) {
    const size_t first = c_.corners.size();
    uint32_t limit[3] = {0, 0, 0};
    int form = -1;  // bit 0: vt present, bit 1: vn present
    auto decline = [&] {
      c_.corners.resize(first);
      return nullptr;
    };
    for (;;) {
      q = lex::skipInlineSpace(q, e);
      if (q == e || *q == '\r' || *q == '\n') break;
      Corner c;
      if (!plainIndex(q, e, c.v) || !slashIndices(q, e, c)) return decline();
      const int f = (c.vt != -1 ? 1 : 0) | (c.vn != -1 ? 2 : 0);
      if (!lex::atValueEnd(q, e) || (form >= 0 && f != form)) return decline();
      form = f;
      limit[0] = std::max(limit[0], uint32_t(c.v) + 1);
      limit[1] = std::max(limit[1], uint32_t(c.vt + 1));
      limit[2] = std::max(limit[2], uint32_t(c.vn + 1));
      c_.corners.push_back(c);
    }
    const char* next = lex::plainLineEnd(q, e);
    const size_t n = c_.corners.size() - first;
    if (!next || n < 3) return decline();
    if (c_.countFaces) {
      countFace(first, n, (form & 1) != 0, (form & 2) != 0, limit);
      c_.corners.resize(first);
      return next;
    }
    for (int k = 0; k < 3; ++k) c_.indexLimit[k] = std::max(c_.indexLimit[k], limit[k]);
    // Filled in place: a Face assembled on the stack and copied stalls on store forwarding.
    Face& face = c_.faces.emplace_back();
    face.firstCorner = uint32_t(first);
    face.cornerCount = uint32_t(n);
    face.hasTexcoords = form & 1;
    face.hasNormals = (form & 2) != 0;
    face.state = c_.state;
    face.loc.line = line;
    return next;
  }

  // Count mode: the face at corners [first, first + n) is tallied, not kept.
  void countFace(size_t first, size_t n, bool hasVt, bool hasVn, const uint32_t limit[3]) {
    if (c_.recordTriangles && c_.countedOnlyPlainTriangles) {
      if (n == 3 && !hasVn) {
        for (size_t k = 0; k < 3; ++k)
          c_.countedCorners.push_back(uint32_t(c_.corners[first + k].v));
      } else {  // the mesh would turn it over or triangulate it: the auto view needs the mesh
        c_.countedOnlyPlainTriangles = false;
        std::vector<uint32_t>().swap(c_.countedCorners);
      }
    }
    for (int k = 0; k < 3; ++k) c_.countedLimit[k] = std::max(c_.countedLimit[k], limit[k]);
    const int32_t m = c_.state.material;
    const size_t slot = m == kInherit ? 0 : size_t(m + 2);
    if (slot >= c_.countedTriangles.size()) {
      c_.countedTriangles.resize(slot + 1, 0);
      c_.countedWithoutVt.resize(slot + 1, 0);
    }
    c_.countedTriangles[slot] += n - 2;
    if (!hasVt) c_.countedWithoutVt[slot] += n - 2;
    ++c_.countedFaces;
    std::vector<uint64_t>& used = c_.countedUsed;
    const size_t words = (size_t(limit[0]) + 63) / 64;
    if (words > used.size()) used.resize(std::max(words, used.size() * 2), 0);
    for (size_t k = 0; k < n; ++k) {
      const uint32_t v = uint32_t(c_.corners[first + k].v);
      used[v >> 6] |= uint64_t(1) << (v & 63);
    }
  }

  void noteAbsolute(int comp, int32_t index) {
    c_.indexLimit[comp] = std::max(c_.indexLimit[comp], uint32_t(index) + 1);
  }

  std::vector<std::string_view> toks_;
  std::vector<uint8_t> rel_;
  // rel_ bits: 1/2/4 = v/vt/vn index is chunk-relative; kHasVt/kHasVn = component present
  static constexpr uint8_t kHasVt = 8, kHasVn = 16;
  size_t withVt_ = 0, withVn_ = 0;  // of the corners just read
  uint8_t anyRel_ = 0;

  void warn(uint32_t line, uint32_t col, std::string msg, std::string category) {
    auto it = c_.diagsPerCategory.find(category);
    if (it == c_.diagsPerCategory.end()) it = c_.diagsPerCategory.emplace(category, 0).first;
    // (As Diagnostics::add: a chunk keeps a superset of what the merged diagnostics keep.)
    if (++it->second > kKeptPerCategory || c_.diags.size() >= kKeptTotal) {
      ++c_.foldedDiags[category];
      return;
    }
    c_.diags.push_back({line, col, std::move(msg), std::move(category)});
  }
  void warnAt(const char* stmt, uint32_t line, const char* ptr, std::string msg,
              std::string category = "obj-syntax") {
    auto pos = lex::locate(textBegin_, stmt, line, ptr);
    warn(pos.line, pos.column, std::move(msg), std::move(category));
  }

  void statement(const char* b, const char* e, uint32_t line) {
    const char* p = b;
    if (const char* q = lex::skipBlank(b, e); e - q >= 5 && std::memcmp(q, "#MRGB", 5) == 0)
      return mrgb(q, q + 5, e, line);
    std::string_view kw = lex::nextToken(p, e);
    if (kw.empty()) return;
    const char* stmt = kw.data();
    if (kw.size() == 1) {
      switch (kw[0]) {
        case 'v':
          return vertex(p, e, stmt, line);
        case 'f':
          return face(p, e, stmt, line);
        case 'l':
          return polyline(p, e, stmt, line);
        case 'p':
          return point(p, e, stmt, line);
        default:
          break;
      }
    } else if (kw.size() == 2 && kw[0] == 'v') {
      switch (kw[1]) {
        case 't':
          return vector3(p, e, stmt, line, c_.texcoords, 1, 0.0f, "vt");
        case 'n':
          return vector3(p, e, stmt, line, c_.normals, 3, 0.0f, "vn");
        case 'p':
          return vector3(p, e, stmt, line, c_.params, 1, 1.0f, "vp");
        default:
          break;
      }
    } else if (kw == "fo") {
      return face(p, e, stmt, line);
    }
    lex::tokenize(p, e, toks_);
    if (kw == "g") return group(line);
    if (kw == "s") return smoothing(stmt, line);
    if (kw == "usemtl") return usemtl(stmt, line);
    if (kw == "o") {
      if (toks_.empty()) return warnAt(stmt, line, stmt, "'o' without a name ignored");
      c_.state.object = c_.objects.intern(lex::join(toks_, 0, toks_.size()));
      return;
    }
    if (kw == "mtllib") return mtllib(stmt, line);
    if (kw == "mg") {
      int64_t v = 0;
      if (!toks_.empty() && toks_[0] == "off") {
        c_.state.mergingGroup = 0;
      } else if (!toks_.empty() && lex::parseInt(toks_[0], v) && v >= 0) {
        c_.state.mergingGroup = int32_t(v);
      } else {
        warnAt(stmt, line, toks_.empty() ? stmt : toks_[0].data(),
               "'mg' expects a group number or 'off'");
      }
      return keepRaw(kw, line);
    }
    if (kw == "lod") {
      int64_t v = 0;
      if (toks_.size() == 1 && lex::parseInt(toks_[0], v) && v >= 0 && v <= 100) {
        c_.state.lod = int32_t(v);
      } else {
        warnAt(stmt, line, toks_.empty() ? stmt : toks_[0].data(), "'lod' expects a level 0..100");
      }
      return keepRaw(kw, line);
    }
    std::string k(kw);
    if (isFreeForm(kw)) {
      // Read after the parse (scene/freeform_surfaces.h), which warns about what it cannot
      // use, 2.11's bzp, cdp and res included; bsp and cdc are not read at all (§1.12).
      if (kw == "bsp" || kw == "cdc")
        warnAt(stmt, line, stmt,
               fmt::format("'{}' is a superseded 2.11 statement (§1.12), not rendered: write it "
                           "as a 3.0 cstype/surf element",
                           excerpt(k)),
               "obj-unrendered:" + k);
      return keepRaw(kw, line);
    }
    if (kw == "bevel" || kw == "c_interp" || kw == "d_interp" || kw == "maplib" || kw == "usemap" ||
        kw == "shadow_obj" || kw == "trace_obj") {
      warnAt(stmt, line, stmt, fmt::format("'{}' accepted and ignored (§1.10)", excerpt(k)),
             "obj-ignored:" + k);
      return keepRaw(kw, line);
    }
    if (kw == "call") {
      // §1.3: executed by CallExpander before chunking (the called file's text follows this
      // line); the statement itself is kept as a record, without a warning. Unexpanded text
      // only notes it, and parseObjText expands and parses again.
      if (!callsExpanded_) c_.sawCall = true;
      return keepRaw(kw, line);
    }
    if (kw == "csh") {
      warnAt(stmt, line, stmt, "'csh' is never executed (it would run a shell command)", "obj-csh");
      return keepRaw(kw, line);
    }
    warnAt(stmt, line, stmt, fmt::format("unknown statement '{}' skipped", excerpt(k)),
           "obj-unknown:" + excerpt(k));
  }

  // A ZBrush `#MRGB` line: 8 hex digits per vertex, MMRRGGBB (mask, red, green, blue), one
  // entry per vertex in order, often with no blank between entries (§4.7). The mask is unused.
  void mrgb(const char* stmt, const char* p, const char* e, uint32_t line) {
    const auto hex = [](char ch) {
      return ch >= '0' && ch <= '9'   ? ch - '0'
             : ch >= 'a' && ch <= 'f' ? ch - 'a' + 10
             : ch >= 'A' && ch <= 'F' ? ch - 'A' + 10
                                      : -1;
    };
    while (true) {
      p = lex::skipBlank(p, e);
      if (p == e) return;
      int digits[8];
      int n = 0;
      while (n < 8 && p + n < e && (digits[n] = hex(p[n])) >= 0) ++n;
      if (n < 8) {
        warnAt(stmt, line, p,
               fmt::format("'#MRGB' entry '{}' is not 8 hex digits (MMRRGGBB): the rest of the "
                           "line is skipped",
                           excerpt(std::string_view(p, size_t(std::min<ptrdiff_t>(e - p, 8))))));
        return;
      }
      const auto byte = [&](int k) { return float(digits[k] * 16 + digits[k + 1]) / 255.0f; };
      c_.mrgb.push_back({byte(2), byte(4), byte(6)});
      p += 8;
    }
  }

  void keepRaw(std::string_view kw, uint32_t line) {
    RawStatement r;
    r.keyword = std::string(kw);
    r.args.reserve(toks_.size());
    for (auto t : toks_) r.args.emplace_back(t);
    r.loc.line = line;
    r.state = c_.state;
    r.before[0] = uint32_t(c_.positions.size());
    r.before[1] = uint32_t(c_.texcoords.size());
    r.before[2] = uint32_t(c_.normals.size());
    r.before[3] = uint32_t(c_.params.size());
    c_.raws.push_back(std::move(r));
  }

  // ---- vertex data -------------------------------------------------------------------------

  // Reads up to `cap` numbers; returns the count of tokens. `bad` points at the first token
  // that is not a finite number, `badIndex` is its position (0 = the first value).
  int numbers(const char*& p, const char* e, float* out, int cap, const char*& bad, bool& nonFinite,
              int* badIndex = nullptr) {
    int n = 0;
    bad = nullptr;
    nonFinite = false;
    for (;;) {
      std::string_view t = lex::nextToken(p, e);
      if (t.empty()) break;
      if (n < cap) {
        float v = 0;
        bool ok = lex::parseFloat(t, v);
        if (ok && !std::isfinite(v)) {
          if (!bad) nonFinite = true;
          ok = false;
        }
        if (!ok && !bad) {
          bad = t.data();
          if (badIndex) *badIndex = n;
        }
        out[n] = ok ? v : 0.0f;
      }
      ++n;
    }
    return n;
  }

  // The words for a value that is not a finite number, quoting a bad token.
  std::string badValue(const char* bad, const char* e, bool nonFinite) {
    if (nonFinite) return "NaN/Inf";
    std::string_view token = lex::nextToken(bad, e);
    return fmt::format("bad number '{}'", excerpt(token));
  }

  // Whether the x y z tokens at p are numbers and at least one overflows float (1e39 reads as
  // inf, while "inf" and "nan" themselves are not numbers here); then `pos` gets them, ±inf
  // for those.
  static bool overflowingCoordinates(const char* p, const char* e, Vec3f& pos) {
    float xyz[3];
    bool overflow = false;
    for (float& v : xyz) {
      const std::string_view t = lex::nextToken(p, e);
      const bool letters = std::any_of(t.begin(), t.end(), [](char c) {
        return std::isalpha(static_cast<unsigned char>(c)) && c != 'e' && c != 'E';
      });
      if (t.empty() || letters || !lex::parseFloat(t, v) || std::isnan(v)) return false;
      overflow |= std::isinf(v);
    }
    if (overflow) pos = Vec3f(xyz[0], xyz[1], xyz[2]);
    return overflow;
  }

  void vertex(const char* p, const char* e, const char* stmt, uint32_t line) {
    float v[7] = {0, 0, 0, 0, 0, 0, 0};
    const char* bad;
    bool nonFinite;
    int badIndex = 0;
    const char* values = p;
    int n = numbers(p, e, v, 7, bad, nonFinite, &badIndex);
    Vec3f pos{v[0], v[1], v[2]};
    float w = 1.0f;
    bool colored = false;
    const char* code = nonFinite ? "obj-nan" : "obj-syntax";
    if (bad && badIndex < 3 && nonFinite && overflowingCoordinates(values, e, pos)) {
      // A finite number beyond float's range (1e39) is a coordinate far beyond the supported
      // range, the load error below (README), not a NaN/Inf to replace.
      bad = nullptr;
    } else if (bad && badIndex < 3) {
      // Replacing keeps the numbering of every later vertex intact (§1.1 numbers).
      warnAt(stmt, line, bad,
             fmt::format("{} coordinate: vertex replaced by (0,0,0)", badValue(bad, e, nonFinite)),
             code);
      pos = Vec3f(0.0f);
    } else if (n < 3) {
      warnAt(stmt, line, stmt, fmt::format("'v' with {} coordinates (needs 3); missing = 0", n));
    } else if (n == 4 || n == 5) {
      w = v[3];
      if (n == 5) warnAt(stmt, line, stmt, "'v' with 5 values: the 5th is ignored");
    } else if (n >= 6) {
      colored = true;
      if (n > 6)
        warnAt(stmt, line, stmt,
               fmt::format("'v' with {} values: read as x y z r g b, the rest ignored (§4.7)", n));
    }
    // A bad weight or colour loses only that value: the position is sound. (Bad values past
    // them are ignored, as the warnings above say.)
    auto badPart = [&](std::string_view part) {
      return nonFinite ? fmt::format("the {} is not finite (NaN/Inf)", part)
                       : fmt::format("{} in the {}", badValue(bad, e, false), part);
    };
    if (bad && badIndex == 3 && n < 6) {
      warnAt(stmt, line, bad, fmt::format("{}: 1 used; the position is kept", badPart("weight w")),
             code);
      w = 1.0f;
    } else if (bad && badIndex >= 3 && badIndex < 6 && n >= 6) {
      warnAt(stmt, line, bad,
             fmt::format("{}: white (1, 1, 1) used, as for a vertex without one; the position is "
                         "kept",
                         badPart("vertex colour")),
             code);
      colored = false;
    }
    if (!c_.farVertex && !withinSupportedRange(pos)) {
      const auto at = lex::locate(textBegin_, stmt, line, stmt);
      c_.farVertex =
          ObjData::FarVertex{uint32_t(c_.positions.size()), pos, {0, at.line}, at.column};
    }
    Vec3f color{v[3], v[4], v[5]};
    addVertex(pos, w, colored ? &color : nullptr);
  }

  void addVertex(const Vec3f& pos, float w, const Vec3f* color) {
    c_.positions.push_back(pos);
    c_.weights.push_back(w);
    c_.hasColor.push_back(color != nullptr);
    if (color && !c_.anyColor) {
      c_.anyColor = true;
      c_.colors.assign(c_.positions.size() - 1, Vec3f(1.0f));
    }
    if (c_.anyColor) c_.colors.push_back(color ? *color : Vec3f(1.0f));
  }

  void vector3(const char* p, const char* e, const char* stmt, uint32_t line,
               std::vector<Vec3f>& out, int required, float lastDefault, const char* kw) {
    float v[3] = {0, 0, lastDefault};
    const char* bad;
    bool nonFinite;
    int n = numbers(p, e, v, 3, bad, nonFinite);
    if (bad) {
      warnAt(
          stmt, line, bad,
          fmt::format("{} in '{}': replaced by 0", nonFinite ? "NaN/Inf value" : "bad number", kw),
          nonFinite ? "obj-nan" : "obj-syntax");
      v[0] = v[1] = 0;
      v[2] = lastDefault;
    } else if (n < required || n == 0) {
      warnAt(
          stmt, line, stmt,
          fmt::format("'{}' with {} values (needs {}); missing = 0", kw, n, std::max(required, 1)));
    } else if (n > 3) {
      warnAt(stmt, line, stmt, fmt::format("'{}' with {} values: extra values ignored", kw, n));
    }
    out.push_back({v[0], v[1], v[2]});
  }

  // ---- elements ----------------------------------------------------------------------------

  enum class IndexError { None, Syntax, Zero };

  // One index at q (stops at '/' or the token end). Relative indices are stored as
  // localCount + ref (may be negative) and flagged for the merge step.
  static IndexError index(const char*& q, const char* te, size_t localCount, int32_t& out,
                          bool& relative) {
    bool neg = false;
    if (q < te && (*q == '-' || *q == '+')) neg = *q++ == '-';
    uint32_t v = 0;
    if (!lex::indexDigits(q, te, v) || (q < te && *q != '/')) return IndexError::Syntax;
    if (v == 0) return IndexError::Zero;
    relative = neg;
    out = neg ? int32_t(int64_t(localCount) - int64_t(v)) : int32_t(v - 1);
    return IndexError::None;
  }

  // Hot path: a corner of positive indices followed by a blank or the end of the statement.
  // Anything else (negative, malformed, glued `\`) returns false and takes the general path.
  [[gnu::always_inline]] bool fastCorner(const char*& p, const char* e) {
    const char* q = p;
    Corner c;
    if (!plainIndex(q, e, c.v) || !slashIndices(q, e, c)) return false;
    if (q < e && !lex::isBlank(*q)) return false;
    withVt_ += c.vt != -1;
    withVn_ += c.vn != -1;
    noteAbsolute(0, c.v);
    noteAbsolute(1, c.vt);
    noteAbsolute(2, c.vn);
    c_.corners.push_back(c);
    rel_.push_back(uint8_t((c.vt != -1 ? kHasVt : 0) | (c.vn != -1 ? kHasVn : 0)));
    p = q;
    return true;
  }

  // Parses corners of f/l into c_.corners; returns false (statement dropped, warning given) on
  // a syntax error. rel_ receives per-corner relative flags (bit 0 v, 1 vt, 2 vn).
  bool corners(const char*& p, const char* e, const char* stmt, uint32_t line, const char* kw) {
    rel_.clear();
    withVt_ = withVn_ = 0;
    anyRel_ = 0;
    size_t first = c_.corners.size();
    for (;;) {
      p = lex::skipBlank(p, e);
      if (p < e && unsigned(*p - '0') <= 9 && fastCorner(p, e)) continue;
      std::string_view t = lex::nextToken(p, e);
      if (t.empty()) return true;
      const char* q = t.data();
      const char* te = q + t.size();
      Corner c;
      uint8_t rel = 0;
      bool r = false;
      const char* at = q;
      IndexError err = index(q, te, c_.positions.size(), c.v, r);
      rel |= r ? 1 : 0;
      if (err == IndexError::None && q < te) {  // at the first '/'
        ++q;
        if (q == te) {
          err = IndexError::Syntax;  // "1/"
        } else if (*q != '/') {
          at = q;
          err = index(q, te, c_.texcoords.size(), c.vt, r);
          rel |= r ? 2 | kHasVt : kHasVt;
        }
        if (err == IndexError::None && q < te) {  // at the second '/'
          at = ++q;
          if (q == te) {
            err = IndexError::Syntax;  // "1//" or "1/2/"
          } else {
            err = index(q, te, c_.normals.size(), c.vn, r);
            rel |= r ? 4 | kHasVn : kHasVn;
            if (err == IndexError::None && q < te) err = IndexError::Syntax;
          }
        }
      }
      if (err != IndexError::None) {
        c_.corners.resize(first);
        warnAt(stmt, line, err == IndexError::Zero ? at : t.data(),
               err == IndexError::Zero
                   ? fmt::format("index 0 in '{}' is invalid (indices start at 1); element skipped",
                                 kw)
                   : fmt::format("malformed corner '{}' in '{}'; element skipped", excerpt(t), kw),
               "obj-index");
        return false;
      }
      // presence from the flags: a chunk-relative index may legitimately be -1 here
      withVt_ += (rel & kHasVt) != 0;
      withVn_ += (rel & kHasVn) != 0;
      anyRel_ |= rel & 7;
      if (!(rel & 1)) noteAbsolute(0, c.v);
      if (!(rel & 2)) noteAbsolute(1, c.vt);
      if (!(rel & 4)) noteAbsolute(2, c.vn);
      c_.corners.push_back(c);
      rel_.push_back(rel);
    }
  }

  // Mixed corner forms (§1.5 RI): a component missing on any corner is absent for the whole
  // element. Then records the fixups of the relative components that remain.
  void finishCorners(size_t first, const char* stmt, uint32_t line, const char* kw, bool& hasVt,
                     bool& hasVn) {
    size_t n = c_.corners.size() - first;
    size_t withVt = withVt_, withVn = withVn_;
    hasVt = withVt == n;
    hasVn = withVn == n;
    if ((withVt == 0 || hasVt) && (withVn == 0 || hasVn) && !anyRel_) return;  // common case
    if ((withVt && !hasVt) || (withVn && !hasVn)) {
      warnAt(stmt, line, stmt,
             fmt::format("mixed corner forms in '{}' (spec-illegal): {} ignored for the whole "
                         "element",
                         kw,
                         (withVt && !hasVt) && (withVn && !hasVn) ? "texture and normal indices"
                         : (withVt && !hasVt)                     ? "texture indices"
                                                                  : "normal indices"),
             "obj-mixed");
    }
    for (size_t i = 0; i < n; ++i) {
      Corner& c = c_.corners[first + i];
      if (!hasVt) c.vt = -1;
      if (!hasVn) c.vn = -1;
      uint8_t rel = rel_[i];
      if (!rel) continue;
      uint32_t base = uint32_t((first + i) * 3);
      if (rel & 1) c_.cornerFixups.push_back(base);
      if ((rel & 2) && hasVt) c_.cornerFixups.push_back(base + 1);
      if ((rel & 4) && hasVn) c_.cornerFixups.push_back(base + 2);
    }
  }

  void face(const char* p, const char* e, const char* stmt, uint32_t line) {
    size_t first = c_.corners.size();
    if (!corners(p, e, stmt, line, "f")) return;
    size_t n = c_.corners.size() - first;
    if (n < 3) {
      c_.corners.resize(first);
      return warnAt(stmt, line, stmt,
                    fmt::format("face with {} corner{} (needs 3); skipped", n, n == 1 ? "" : "s"),
                    "obj-index");
    }
    Face f;
    finishCorners(first, stmt, line, "f", f.hasTexcoords, f.hasNormals);
    f.firstCorner = uint32_t(first);
    f.cornerCount = uint32_t(n);
    f.state = c_.state;
    f.loc.line = line;
    c_.faces.push_back(f);
  }

  void polyline(const char* p, const char* e, const char* stmt, uint32_t line) {
    size_t first = c_.corners.size();
    if (!corners(p, e, stmt, line, "l")) return;
    bool hadVn = false;
    for (size_t i = first; i < c_.corners.size(); ++i) {
      hadVn |= (rel_[i - first] & kHasVn) != 0;
      c_.corners[i].vn = -1;
      rel_[i - first] &= uint8_t(~(4 | kHasVn));
    }
    withVn_ = 0;
    // §1.5 RI: `l v//vn` is not spec; be lenient and drop the normals.
    if (hadVn) warnAt(stmt, line, stmt, "'l' has no normal form: vertex normals ignored");
    size_t n = c_.corners.size() - first;
    if (n < 2) {
      c_.corners.resize(first);
      return warnAt(stmt, line, stmt, fmt::format("line with {} vertex (needs 2); skipped", n),
                    "obj-index");
    }
    bool hasVt, hasVn;
    finishCorners(first, stmt, line, "l", hasVt, hasVn);
    Polyline l;
    l.firstCorner = uint32_t(first);
    l.cornerCount = uint32_t(n);
    l.state = c_.state;
    l.loc.line = line;
    c_.lines.push_back(l);
  }

  void point(const char* p, const char* e, const char* stmt, uint32_t line) {
    size_t first = c_.pointIndices.size();
    size_t fixFirst = c_.pointFixups.size();
    for (;;) {
      std::string_view t = lex::nextToken(p, e);
      if (t.empty()) break;
      const char* q = t.data();
      int32_t v = -1;
      bool rel = false;
      IndexError err = index(q, q + t.size(), c_.positions.size(), v, rel);
      if (err == IndexError::None && q != t.data() + t.size()) err = IndexError::Syntax;
      if (err != IndexError::None) {
        c_.pointIndices.resize(first);
        c_.pointFixups.resize(fixFirst);
        return warnAt(stmt, line, t.data(),
                      err == IndexError::Zero
                          ? std::string("index 0 in 'p' is invalid; element skipped")
                          : fmt::format("malformed index '{}' in 'p'; element skipped", excerpt(t)),
                      "obj-index");
      }
      if (rel)
        c_.pointFixups.push_back(uint32_t(c_.pointIndices.size()));
      else
        noteAbsolute(0, v);
      c_.pointIndices.push_back(v);
    }
    size_t n = c_.pointIndices.size() - first;
    if (n == 0) return warnAt(stmt, line, stmt, "'p' without vertices; skipped", "obj-index");
    PointSet s;
    s.firstIndex = uint32_t(first);
    s.count = uint32_t(n);
    s.state = c_.state;
    s.loc.line = line;
    c_.points.push_back(s);
  }

  // ---- state -------------------------------------------------------------------------------

  void group(uint32_t line) {
    std::vector<std::string> names;
    // Repeated names count once. A few names are compared directly; more go through a set,
    // which keeps a line of 100,000 names linear (comparing each with all before took a
    // minute).
    if (toks_.size() <= 8) {
      for (auto t : toks_)
        if (std::find(names.begin(), names.end(), t) == names.end()) names.emplace_back(t);
    } else {
      std::unordered_set<std::string_view> seen;
      for (auto t : toks_)
        if (seen.insert(t).second) names.emplace_back(t);
    }
    if (names.empty()) names.push_back("default");  // §1.9
    c_.state.groupSet = c_.groups.intern(names);
  }

  void smoothing(const char* stmt, uint32_t line) {
    int64_t v = 0;
    if (toks_.size() >= 1 && (toks_[0] == "off" || toks_[0] == "OFF")) {
      c_.state.smoothingGroup = 0;
    } else if (toks_.size() >= 1 && lex::parseInt(toks_[0], v) && v >= 0 && v <= INT32_MAX) {
      c_.state.smoothingGroup = int32_t(v);
    } else {
      return warnAt(stmt, line, toks_.empty() ? stmt : toks_[0].data(),
                    "'s' expects a group number or 'off'; ignored");
    }
    if (toks_.size() > 1) warnAt(stmt, line, toks_[1].data(), "extra arguments to 's' ignored");
  }

  void usemtl(const char* stmt, uint32_t line) {
    if (toks_.empty()) return warnAt(stmt, line, stmt, "'usemtl' without a name ignored");
    // Names are the trimmed rest of the line, like newmtl (§2.1 de facto).
    std::string name = lex::join(toks_, 0, toks_.size());
    if (name == "(null)") {  // some exporters: "no material" (§4.11)
      c_.state.material = -1;
      return;
    }
    c_.state.material = c_.materials.intern(name, SourceLoc{0, line});
  }

  void mtllib(const char* stmt, uint32_t line) {
    if (toks_.empty()) return warnAt(stmt, line, stmt, "'mtllib' without a file name ignored");
    std::string_view whole(toks_.front().data(), size_t(toks_.back().data() + toks_.back().size() -
                                                        toks_.front().data()));
    std::string remainder = whole.find('\n') == std::string_view::npos
                                ? std::string(whole)
                                : lex::join(toks_, 0, toks_.size());
    // §4.10: `\ ` escapes and double quotes group words; otherwise blanks separate files.
    const std::vector<lex::FileName> names = lex::fileNames(remainder);
    uint32_t statement = c_.mtllibStatements++;
    // The remainder only with the statement's first name (the loader reads no other): a copy
    // with each of 200,000 names on one line took all the memory there was.
    bool first = true;
    for (const lex::FileName& n : names)
      if (!n.name.empty()) {
        c_.libraries.push_back(
            {n.name, SourceLoc{0, line}, statement, first ? remainder : std::string()});
        first = false;
      }
  }
};

}  // namespace

void parseChunk(const char* textBegin, const char* textEnd, Chunk& c, bool callsExpanded) {
  ChunkParser(textBegin, textEnd, c, callsExpanded).run();
}

}  // namespace illum::objparse
