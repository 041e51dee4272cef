// OBJ reader. Design (DESIGN.md §11): the buffer is cut into chunks at statement boundaries;
// every chunk is parsed independently into its own lists with chunk-local numbering (relative
// indices are kept relative to the chunk's own vertex counts, state the chunk did not set is
// "inherit"), then a merge step resolves everything with prefix sums. A single chunk goes
// through exactly the same code, so the result cannot depend on the thread count.
// Speed: plain `v`/`vt`/`vn`/`vp`/`f` lines take a fast path that declines to the general one
// on anything unusual; there is one chunk per thread, the first chunk's lists become the result
// and later chunks are appended (one task per kind of list); the big lists ask for huge pages.
#include "scene/obj_parser.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <unordered_map>

#include "core/page_release.h"
#include "scene/model.h"
#include "scene/text_lexer.h"

namespace illum {
namespace {

constexpr int32_t kInherit = INT32_MIN;   // state not set inside this chunk
constexpr int32_t kBadIndex = INT32_MIN;  // relative index that reached before the first entry

size_t gChunkSize = size_t(1) << 20;

struct LocalDiag {
  uint32_t line = 0;  // chunk-relative, 1-based
  uint32_t column = 0;
  std::string message;
  std::string category;
};

// Distinct strings in first-use order.
struct NameTable {
  std::vector<std::string> names;
  std::vector<SourceLoc> locs;  // first use, chunk-relative line
  std::unordered_map<std::string, int32_t> index;
  int32_t intern(const std::string& name, SourceLoc loc = {}) {
    auto [it, inserted] = index.try_emplace(name, int32_t(names.size()));
    if (inserted) {
      names.push_back(name);
      locs.push_back(loc);
    }
    return it->second;
  }
};

// Seeded with set 0 = {"default"} like ObjData::groupSets, so the first chunk's numbering is
// already the final one.
struct GroupTable {
  std::vector<std::vector<std::string>> sets{{"default"}};
  std::map<std::vector<std::string>, int32_t> index{{{"default"}, 0}};
  int32_t intern(const std::vector<std::string>& set) {
    auto [it, inserted] = index.try_emplace(set, int32_t(sets.size()));
    if (inserted) sets.push_back(set);
    return it->second;
  }
};

// Everything one chunk produced, numbered locally.
struct Chunk {
  const char* begin = nullptr;
  const char* end = nullptr;
  uint32_t lineCount = 0;

  std::vector<Vec3f> positions;
  std::vector<float> weights;
  std::vector<Vec3f> colors;  // filled only once a coloured vertex was seen
  std::vector<uint8_t> hasColor;
  bool anyColor = false;
  std::vector<Vec3f> texcoords, normals, params;

  std::vector<Corner> corners;
  std::vector<Face> faces;
  std::vector<Polyline> lines;
  std::vector<int32_t> pointIndices;
  std::vector<PointSet> points;
  // Components holding a chunk-relative index: corner * 3 + (0 v, 1 vt, 2 vn).
  std::vector<uint32_t> cornerFixups;
  std::vector<uint32_t> pointFixups;
  // 1 + the largest absolute index per component (v, vt, vn): when these fit the final counts
  // and no relative index underflowed, the merge can skip checking every corner.
  uint32_t indexLimit[3] = {0, 0, 0};

  NameTable materials, objects;
  GroupTable groups;
  std::vector<ObjData::LibraryRef> libraries;
  uint32_t mtllibStatements = 0;
  std::vector<RawStatement> raws;
  std::vector<LocalDiag> diags;
  std::vector<LocalDiag> mergeDiags;  // index validation, filled in the merge step
  ElementState state;                 // state at the end of the chunk (local encoding)
  bool sawCall = false;               // a `call` statement that was not expanded yet (§1.3)

  // Modes (ObjParseOptions): count fast-path faces instead of storing them; drop parsed pages of
  // the text (a file mapping) from the process as the parse moves on.
  bool countFaces = false;
  bool releaseText = false;
  // Counted faces. Triangles by material slot: 0 = inherited state, m + 2 = local material m
  // (so 1 = no usemtl yet); the merge maps the slots to final material indices.
  uint64_t countedFaces = 0;
  std::vector<uint64_t> countedTriangles, countedWithoutVt;
  std::vector<uint64_t> countedUsed;  // bitmap of absolute position indices
  uint32_t countedLimit[3] = {0, 0, 0};

  // merge bookkeeping (keep lists empty = every element kept)
  std::vector<uint8_t> faceKeep, lineKeep, pointKeep;
  size_t keptFaces = 0, keptLines = 0, keptPoints = 0;
  std::vector<std::pair<uint32_t, uint32_t>> droppedCorners;  // (first, count), sorted
  size_t droppedCornerCount = 0, droppedPointIndexCount = 0;
};

// The big lists are written once, front to back. Transparent huge pages turn that into one page
// fault per 2 MiB instead of one per 4 KiB (only a hint: ignored where THP is off).
void adviseHugePages(const void* data, size_t bytes) {
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  if (bytes < 2 * kHuge) return;
  uintptr_t b = (uintptr_t(data) + kHuge - 1) & ~(kHuge - 1);
  uintptr_t e = (uintptr_t(data) + bytes) & ~(kHuge - 1);
  if (e > b) ::madvise(reinterpret_cast<void*>(b), e - b, MADV_HUGEPAGE);
}

template <class T>
void reserveHuge(std::vector<T>& v, size_t n) {
  v.reserve(n);
  adviseHugePages(v.data(), v.capacity() * sizeof(T));
}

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
        released = releaseText(released, p);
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
      statement(p, le, line);
      line += physical;
      p = le < c_.end ? le + 1 : c_.end;
    }
    c_.lineCount = line - 1;
    if (c_.releaseText) releaseText(released, c_.end);
  }

 private:
  static constexpr size_t kReleaseStep = size_t(4) << 20;

  // A file mapping's text is mapped in a stretch ahead of the parse (one system call instead of
  // a page fault per few pages), so that only about two steps of it are resident at a time, not
  // the whole file. Returns the end of what is mapped: kReleaseStep past `from`, at most the
  // chunk's end. (Only a hint: where MADV_POPULATE_READ is unknown the pages fault in as read.)
  const char* mapText(const char* from) const {
    if (from >= c_.end) return from;
    const char* to = size_t(c_.end - from) > kReleaseStep ? from + kReleaseStep : c_.end;
    const uintptr_t page = uintptr_t(::sysconf(_SC_PAGESIZE));
    const uintptr_t b = uintptr_t(from) & ~(page - 1);
    ::madvise(reinterpret_cast<void*>(b), uintptr_t(to) - b, MADV_POPULATE_READ);
    return to;
  }

  // Drops the whole pages of [from, to) from the process's memory: they are the file's own
  // pages of a private read-only mapping, so the kernel reads them back from the page cache if
  // anything (a diagnostic, a neighbouring chunk) touches them again. Returns where it stopped.
  static const char* releaseText(const char* from, const char* to) {
    const uintptr_t page = uintptr_t(::sysconf(_SC_PAGESIZE));
    const uintptr_t b = (uintptr_t(from) + page - 1) & ~(page - 1);
    const uintptr_t e = uintptr_t(to) & ~(page - 1);
    if (e <= b) return from;
    ::madvise(reinterpret_cast<void*>(b), e - b, MADV_DONTNEED);
    return reinterpret_cast<const char*>(e);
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
    if (!next || n != 3) return nullptr;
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

  // A positive index of at most 9 digits (so it cannot overflow), stored 0-based.
  [[gnu::always_inline]] static bool plainIndex(const char*& q, const char* e, int32_t& out) {
    uint32_t value;
    if (e - q >= 8) {
      if (int n = lex::leadingDigits8(q, value); n < 8) {
        if (n == 0 || value == 0) return false;
        q += n;
        out = int32_t(value - 1);
        return true;
      }
    }
    const char* d = q;
    uint32_t v = 0;
    while (q < e && unsigned(*q - '0') <= 9 && q - d < 9) v = v * 10 + uint32_t(*q++ - '0');
    if (q == d || v == 0 || (q < e && unsigned(*q - '0') <= 9)) return false;
    out = int32_t(v - 1);
    return true;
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
      int f = 0;
      if (!plainIndex(q, e, c.v)) return decline();
      if (q < e && *q == '/') {
        ++q;
        if (q < e && *q != '/') {
          if (!plainIndex(q, e, c.vt)) return decline();
          f |= 1;
        }
        if (q < e && *q == '/') {
          ++q;
          if (!plainIndex(q, e, c.vn)) return decline();
          f |= 2;
        }
      }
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
      countFace(first, n, (form & 1) != 0, limit);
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
  void countFace(size_t first, size_t n, bool hasVt, const uint32_t limit[3]) {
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
    c_.diags.push_back({line, col, std::move(msg), std::move(category)});
  }
  void warnAt(const char* stmt, uint32_t line, const char* ptr, std::string msg,
              std::string category = "obj-syntax") {
    auto pos = lex::locate(textBegin_, stmt, line, ptr);
    warn(pos.line, pos.column, std::move(msg), std::move(category));
  }

  void statement(const char* b, const char* e, uint32_t line) {
    const char* p = b;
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
      warnAt(stmt, line, stmt,
             fmt::format("free-form statement '{}' kept, not rendered yet", excerpt(k)),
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

  void keepRaw(std::string_view kw, uint32_t line) {
    RawStatement r;
    r.keyword = std::string(kw);
    r.args.reserve(toks_.size());
    for (auto t : toks_) r.args.emplace_back(t);
    r.loc.line = line;
    c_.raws.push_back(std::move(r));
  }

  // ---- vertex data -------------------------------------------------------------------------

  // Reads up to `cap` numbers; returns the count of tokens. `bad` points at the first token
  // that is not a finite number.
  int numbers(const char*& p, const char* e, float* out, int cap, const char*& bad,
              bool& nonFinite) {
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
        if (!ok && !bad) bad = t.data();
        out[n] = ok ? v : 0.0f;
      }
      ++n;
    }
    return n;
  }

  void vertex(const char* p, const char* e, const char* stmt, uint32_t line) {
    float v[7] = {0, 0, 0, 0, 0, 0, 0};
    const char* bad;
    bool nonFinite;
    int n = numbers(p, e, v, 7, bad, nonFinite);
    Vec3f pos{v[0], v[1], v[2]};
    float w = 1.0f;
    bool colored = false;
    if (bad) {
      // Replacing keeps the numbering of every later vertex intact (§1.1 numbers).
      const char* scan = bad;
      std::string_view token = lex::nextToken(scan, e);
      warnAt(stmt, line, bad,
             nonFinite ? "NaN/Inf coordinate: vertex replaced by (0,0,0)"
                       : fmt::format("bad number '{}': vertex replaced by (0,0,0)", excerpt(token)),
             nonFinite ? "obj-nan" : "obj-syntax");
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
    const char* d = q;
    int64_t v = 0;
    while (q < te && unsigned(*q - '0') <= 9) {
      v = v * 10 + (*q - '0');
      if (v > INT32_MAX) return IndexError::Syntax;
      ++q;
    }
    if (q == d || (q < te && *q != '/')) return IndexError::Syntax;
    if (v == 0) return IndexError::Zero;
    relative = neg;
    out = neg ? int32_t(int64_t(localCount) - v) : int32_t(v - 1);
    return IndexError::None;
  }

  // Hot path: a corner of positive indices followed by a blank or the end of the statement.
  // Anything else (negative, malformed, glued `\`) returns false and takes the general path.
  [[gnu::always_inline]] bool fastCorner(const char*& p, const char* e) {
    const char* q = p;
    auto num = [&](int32_t& out) {
      const char* d = q;
      uint32_t v = 0;
      while (q < e && unsigned(*q - '0') <= 9 && q - d < 9) v = v * 10 + uint32_t(*q++ - '0');
      if (q == d || v == 0 || (q < e && unsigned(*q - '0') <= 9)) return false;
      out = int32_t(v - 1);
      return true;
    };
    Corner c;
    if (!num(c.v)) return false;
    if (q < e && *q == '/') {
      ++q;
      if (q < e && *q != '/' && !num(c.vt)) return false;
      if (q < e && *q == '/') {
        ++q;
        if (!num(c.vn)) return false;
      }
    }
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
    for (auto t : toks_) {
      std::string s(t);
      if (std::find(names.begin(), names.end(), s) == names.end()) names.push_back(std::move(s));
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
    std::vector<std::string> names;
    std::string cur;
    bool quoted = false, have = false;
    for (size_t i = 0; i < remainder.size(); ++i) {
      char ch = remainder[i];
      if (ch == '\\' && i + 1 < remainder.size() &&
          (remainder[i + 1] == ' ' || remainder[i + 1] == '\t')) {
        cur += remainder[++i];
        have = true;
      } else if (ch == '"') {
        quoted = !quoted;
        have = true;
      } else if (!quoted && lex::isBlank(ch)) {
        if (have && cur != "\\") names.push_back(cur);
        cur.clear();
        have = false;
      } else {
        cur += ch;
        have = true;
      }
    }
    if (have && cur != "\\") names.push_back(cur);
    uint32_t statement = c_.mtllibStatements++;
    for (auto& n : names) {
      std::replace(n.begin(), n.end(), '\\', '/');
      if (n.empty()) continue;
      c_.libraries.push_back({n, SourceLoc{0, line}, statement, remainder});
    }
  }
};

// ---- merge ---------------------------------------------------------------------------------

struct Bases {
  size_t pos = 0, vt = 0, vn = 0, vp = 0;
  uint32_t line = 0;
};

// An index found invalid at merge time; located in the text afterwards.
struct BadRef {
  uint32_t line;    // chunk-relative statement line
  uint32_t corner;  // token number after the keyword
  int comp;         // 0 v, 1 vt, 2 vn
  const char* kw;
  size_t count;
  bool attributeOnly = false;  // a face's bad vt/vn: that attribute is dropped, the face kept
};

// Re-reads the statement starting at `stmt` to point the message at the bad component.
LocalDiag badIndexDiag(const char* textBegin, const char* stmt, const char* e, const BadRef& r) {
  const char* p = stmt;
  lex::nextToken(p, e);  // keyword
  std::string_view t;
  for (uint32_t i = 0; i <= r.corner; ++i) t = lex::nextToken(p, e);
  const char* q = t.data();
  const char* te = q + t.size();
  for (int c = 0; c < r.comp; ++c) {
    while (q < te && *q != '/') ++q;
    if (q < te) ++q;
  }
  const char* ce = q;
  while (ce < te && *ce != '/') ++ce;
  std::string_view tok(q, size_t(ce - q));
  static const char* const kind[] = {"v", "vt", "vn"};
  auto pos = lex::locate(textBegin, stmt, r.line, q);
  LocalDiag d;
  d.line = pos.line;
  d.column = pos.column;
  if (!tok.empty() && tok[0] == '-')
    d.message = fmt::format(
        "relative index {} in '{}' reaches before the first {}; element "
        "skipped",
        tok, r.kw, kind[r.comp]);
  else if (r.attributeOnly)
    d.message = fmt::format(
        "index {} in '{}' is out of range ({} {} defined); the face keeps its positions "
        "without {}",
        tok, r.kw, r.count, kind[r.comp], r.comp == 1 ? "texture coordinates" : "normals");
  else
    d.message = fmt::format("index {} in '{}' is out of range ({} {} defined); element skipped",
                            tok, r.kw, r.count, kind[r.comp]);
  d.category = "obj-index";
  return d;
}

// Applies the chunk's vertex bases to its relative indices and validates every index against
// the final counts (absolute indices may point forward, to vertices defined later).
void resolveChunk(Chunk& c, const Bases& b, const size_t counts[3], const char* textBegin) {
  const size_t base[3] = {b.pos, b.vt, b.vn};
  int32_t* comp = reinterpret_cast<int32_t*>(c.corners.data());
  static_assert(sizeof(Corner) == 3 * sizeof(int32_t));
  // A resolved relative index is below its base + the chunk's own count, so below the final
  // count: it can only be bad by reaching before the first entry.
  bool underflow = false;
  for (uint32_t f : c.cornerFixups) {
    int64_t v = int64_t(comp[f]) + int64_t(base[f % 3]);
    underflow |= v < 0;
    comp[f] = v < 0 ? kBadIndex : int32_t(v);
  }
  for (uint32_t f : c.pointFixups) {
    int64_t v = int64_t(c.pointIndices[f]) + int64_t(b.pos);
    underflow |= v < 0;
    c.pointIndices[f] = v < 0 ? kBadIndex : int32_t(v);
  }
  if (!underflow && c.indexLimit[0] <= counts[0] && c.indexLimit[1] <= counts[1] &&
      c.indexLimit[2] <= counts[2]) {
    c.keptFaces = c.faces.size();  // keep lists stay empty: everything is kept
    c.keptLines = c.lines.size();
    c.keptPoints = c.points.size();
    return;
  }
  std::vector<BadRef> bad;
  const uint32_t nv = uint32_t(std::min<size_t>(counts[0], INT32_MAX));
  const int32_t nvt = int32_t(std::min<size_t>(counts[1], INT32_MAX));
  const int32_t nvn = int32_t(std::min<size_t>(counts[2], INT32_MAX));
  auto check = [&](uint32_t first, uint32_t n, uint32_t line, const char* kw) {
    const Corner* k = c.corners.data() + first;
    for (uint32_t i = 0; i < n; ++i) {
      // -1 = absent is fine for vt/vn; kBadIndex and anything >= count is not
      int j = uint32_t(k[i].v) >= nv             ? 0
              : (k[i].vt < -1 || k[i].vt >= nvt) ? 1
              : (k[i].vn < -1 || k[i].vn >= nvn) ? 2
                                                 : -1;
      if (j >= 0) {
        bad.push_back({line, i, j, kw, counts[j]});
        return false;
      }
    }
    return true;
  };
  // A face whose positions are valid keeps them: a bad vt or vn index drops only that
  // attribute of the face (README, partial faces), and one message says so.
  auto repairFace = [&](Face& f) {
    Corner* k = c.corners.data() + f.firstCorner;
    for (uint32_t i = 0; i < f.cornerCount; ++i)
      if (uint32_t(k[i].v) >= nv) return;
    for (int comp : {1, 2}) {
      const int32_t limit = comp == 1 ? nvt : nvn;
      for (uint32_t i = 0; i < f.cornerCount; ++i) {
        const int32_t idx = comp == 1 ? k[i].vt : k[i].vn;
        if (idx < -1 || idx >= limit) {
          bad.push_back({f.loc.line, i, comp, "f", counts[comp], true});
          for (uint32_t q = 0; q < f.cornerCount; ++q) (comp == 1 ? k[q].vt : k[q].vn) = -1;
          (comp == 1 ? f.hasTexcoords : f.hasNormals) = false;
          break;
        }
      }
    }
  };
  for (Face& f : c.faces) repairFace(f);
  // Faces and polylines: keep the valid ones, remember the corner runs of the others.
  auto checkElements = [&](const auto& elements, auto& keep, auto& kept, const char* keyword) {
    keep.resize(elements.size());
    for (size_t i = 0; i < elements.size(); ++i) {
      const auto& el = elements[i];
      bool ok = check(el.firstCorner, el.cornerCount, el.loc.line, keyword);
      keep[i] = ok;
      if (ok) {
        ++kept;
      } else {
        c.droppedCorners.emplace_back(el.firstCorner, el.cornerCount);
        c.droppedCornerCount += el.cornerCount;
      }
    }
  };
  checkElements(c.faces, c.faceKeep, c.keptFaces, "f");
  checkElements(c.lines, c.lineKeep, c.keptLines, "l");
  c.pointKeep.resize(c.points.size());
  for (size_t i = 0; i < c.points.size(); ++i) {
    const PointSet& s = c.points[i];
    bool ok = true;
    for (uint32_t k = 0; k < s.count && ok; ++k) {
      if (uint32_t(c.pointIndices[s.firstIndex + k]) >= nv) {
        ok = false;
        bad.push_back({s.loc.line, k, 0, "p", counts[0]});
      }
    }
    c.pointKeep[i] = ok;
    if (ok)
      ++c.keptPoints;
    else
      c.droppedPointIndexCount += s.count;
  }
  std::sort(c.droppedCorners.begin(), c.droppedCorners.end());
  if (bad.empty()) return;
  // One pass over the chunk's statements finds the lines of all bad references.
  std::stable_sort(bad.begin(), bad.end(),
                   [](const BadRef& x, const BadRef& y) { return x.line < y.line; });
  const char* p = c.begin;
  uint32_t line = 1;
  size_t j = 0;
  while (p < c.end && j < bad.size()) {
    uint32_t physical;
    bool unterminated;
    const char* le = lex::logicalLineEnd(p, c.end, physical, unterminated);
    for (; j < bad.size() && bad[j].line == line; ++j)
      c.mergeDiags.push_back(badIndexDiag(textBegin, p, le, bad[j]));
    line += physical;
    p = le < c.end ? le + 1 : c.end;
  }
}

bool kept(const std::vector<uint8_t>& keep, size_t k) { return keep.empty() || keep[k]; }

bool isIdentity(const std::vector<int32_t>& map) {
  for (size_t k = 0; k < map.size(); ++k)
    if (map[k] != int32_t(k)) return false;
  return true;
}

struct Remap {
  std::vector<int32_t> material, group, object;
  ElementState inherited;
};

bool isIdentity(const Remap& r) {
  return isIdentity(r.material) && isIdentity(r.group) && isIdentity(r.object);
}

ElementState resolveState(const ElementState& s, const Remap& r) {
  ElementState o;
  const ElementState& in = r.inherited;
  o.material = s.material == kInherit ? in.material
               : s.material < 0       ? s.material
                                      : r.material[size_t(s.material)];
  o.groupSet = s.groupSet == kInherit ? in.groupSet : r.group[size_t(s.groupSet)];
  o.object = s.object == kInherit ? in.object
             : s.object < 0       ? s.object  // -1 (no object) in the first chunk's state
                                  : r.object[size_t(s.object)];
  o.smoothingGroup = s.smoothingGroup == kInherit ? in.smoothingGroup : s.smoothingGroup;
  o.mergingGroup = s.mergingGroup == kInherit ? in.mergingGroup : s.mergingGroup;
  o.lod = s.lod == kInherit ? in.lod : s.lod;
  return o;
}

// resolveState for runs of elements with the same state (the usual case): remembers the last.
class StateResolver {
 public:
  explicit StateResolver(const Remap& r) : r_(r) {}
  const ElementState& operator()(const ElementState& s) {
    static_assert(sizeof(ElementState) == 6 * sizeof(int32_t));  // no padding to compare
    if (!valid_ || std::memcmp(&s, &in_, sizeof s) != 0) {
      in_ = s;
      out_ = resolveState(s, r_);
      valid_ = true;
    }
    return out_;
  }

 private:
  const Remap& r_;
  ElementState in_, out_;
  bool valid_ = false;
};

// Output offsets of a chunk's kept elements.
struct Out {
  size_t face = 0, line = 0, corner = 0, point = 0, pointIndex = 0;
};

struct MergeContext {
  std::vector<Chunk>& chunks;
  const std::vector<Bases>& bases;
  const std::vector<Remap>& remaps;
  const std::vector<Out>& outs;  // nChunks + 1 entries: the last one holds the totals
};

// The first chunk already uses the final numbering, state encoding and lines (ChunkParser::run);
// with nothing dropped its elements stay as they are. (Every dropped element has corners or
// point indices, so "nothing dropped" is this test.)
bool firstChunkFinal(const MergeContext& m) {
  const Chunk& c = m.chunks[0];
  return isIdentity(m.remaps[0]) && c.droppedCorners.empty() && c.droppedPointIndexCount == 0;
}

template <class T>
void freeList(std::vector<T>& v) {
  std::vector<T>().swap(v);  // (`v = {}` would only clear it and keep the memory)
}

// Moves a later chunk's list to the end of a result list that has room for it, a block at a
// time, returning the pages of each block it has passed (copied or skipped) to the kernel as it
// goes, and frees the list at the end: a list is never held twice, whole. (The release is what
// makes that true: a list freed only after its copy may be in a heap that keeps the memory.)
template <class T>
class ListDrain {
 public:
  static constexpr size_t kBlock = (size_t(1) << 20) / sizeof(T) + 1;  // elements per block

  explicit ListDrain(std::vector<T>& from)
      : from_(from), released_(reinterpret_cast<const char*>(from.data())) {}
  ~ListDrain() { freeList(from_); }
  ListDrain(const ListDrain&) = delete;
  ListDrain& operator=(const ListDrain&) = delete;

  // Appends from[first, last) to `out` (no reallocation: its capacity was reserved), then calls
  // fix(element) on every appended element.
  template <class F>
  void append(std::vector<T>& out, size_t first, size_t last, F&& fix) {
    while (first < last) {
      const size_t n = std::min(kBlock, last - first);
      const size_t at = out.size();
      out.insert(out.end(), from_.begin() + ptrdiff_t(first), from_.begin() + ptrdiff_t(first + n));
      for (size_t k = at; k < out.size(); ++k) fix(out[k]);
      first += n;
      passed(first);
    }
  }
  void append(std::vector<T>& out, size_t first, size_t last) {
    append(out, first, last, [](T&) {});
  }
  // Everything before element `end` will not be read again.
  void passed(size_t end) {
    released_ = releaseConsumedPrefix(released_, reinterpret_cast<const char*>(from_.data() + end),
                                      kReleaseStep);
  }
  const std::vector<T>& list() const { return from_; }

 private:
  static constexpr size_t kReleaseStep = size_t(1) << 20;
  std::vector<T>& from_;
  const char* released_;
};

template <class T>
void append(std::vector<T>& out, std::vector<T>& from) {
  ListDrain<T>(from).append(out, 0, from.size());
}

void mergeVertices(ObjData& obj, const MergeContext& m, bool anyColor) {
  const Bases& tot = m.bases.back();
  reserveHuge(obj.positions, tot.pos);
  reserveHuge(obj.weights, tot.pos);
  reserveHuge(obj.hasVertexColor, tot.pos);
  reserveHuge(obj.texcoords, tot.vt);
  reserveHuge(obj.normals, tot.vn);
  reserveHuge(obj.paramVertices, tot.vp);
  if (anyColor) {
    reserveHuge(obj.vertexColors, tot.pos);
    obj.vertexColors.resize(obj.positions.size(), Vec3f(1.0f));  // first chunk had none
  }
  for (size_t i = 1; i < m.chunks.size(); ++i) {
    Chunk& c = m.chunks[i];
    if (anyColor) obj.vertexColors.resize(obj.positions.size(), Vec3f(1.0f));
    if (c.anyColor) append(obj.vertexColors, c.colors);
    append(obj.positions, c.positions);
    append(obj.weights, c.weights);
    append(obj.hasVertexColor, c.hasColor);
    append(obj.texcoords, c.texcoords);
    append(obj.normals, c.normals);
    append(obj.paramVertices, c.params);
  }
  if (anyColor) obj.vertexColors.resize(obj.positions.size(), Vec3f(1.0f));
}

// Corners of the kept elements, without the ranges of dropped ones.
void mergeCorners(std::vector<Corner>& out, const MergeContext& m) {
  reserveHuge(out, m.outs.back().corner);
  for (size_t i = 0; i < m.chunks.size(); ++i) {
    Chunk& c = m.chunks[i];
    const bool inPlace = i == 0;  // the first chunk's corners are `out` itself
    const size_t n = inPlace ? out.size() : c.corners.size();
    size_t w = 0, rd = 0;
    std::optional<ListDrain<Corner>> drain;  // later chunks: copied, then freed
    if (!inPlace) drain.emplace(c.corners);
    auto keep = [&](size_t from, size_t to) {
      if (inPlace) {
        if (w != from)
          std::memmove(out.data() + w, out.data() + from, (to - from) * sizeof(Corner));
        w += to - from;
      } else {
        drain->append(out, from, to);
      }
    };
    for (auto [first, count] : c.droppedCorners) {
      keep(rd, first);
      rd = first + count;
    }
    keep(rd, n);
    if (inPlace) out.resize(w);
  }
}

// Remaps a chunk's first-corner numbers: new = offset + old - corners dropped before it.
// Call with increasing `old` (dropped ranges are sorted).
class CornerRemapper {
 public:
  CornerRemapper(const Chunk& c, size_t offset) : c_(c), offset_(offset) {}
  uint32_t operator()(uint32_t old) {
    while (next_ < c_.droppedCorners.size() && c_.droppedCorners[next_].first < old)
      dropped_ += c_.droppedCorners[next_++].second;
    return uint32_t(offset_ + old - dropped_);
  }

 private:
  const Chunk& c_;
  size_t offset_, next_ = 0, dropped_ = 0;
};

// Faces or polylines: kept ones, with final first corner, state and line.
template <class E>
void mergeElements(std::vector<E>& out, std::vector<E> Chunk::*list,
                   std::vector<uint8_t> Chunk::*keepList, size_t Out::*outField,
                   const MergeContext& m) {
  reserveHuge(out, m.outs.back().*outField);
  for (size_t i = 0; i < m.chunks.size(); ++i) {
    Chunk& c = m.chunks[i];
    const std::vector<uint8_t>& keep = c.*keepList;
    const Remap& r = m.remaps[i];
    const uint32_t lineBase = m.bases[i].line;
    CornerRemapper first(c, m.outs[i].corner);
    StateResolver state(r);
    auto finish = [&](E& e) {
      e.firstCorner = first(e.firstCorner);
      e.state = state(e.state);
      e.loc.line += lineBase;
    };
    if (i == 0) {  // in place
      if (firstChunkFinal(m)) continue;
      size_t w = 0;
      for (size_t k = 0; k < out.size(); ++k) {
        if (!kept(keep, k)) continue;
        out[w] = out[k];
        finish(out[w++]);
      }
      out.resize(w);
      continue;
    }
    ListDrain<E> src(c.*list);
    const size_t n = src.list().size();
    if (keep.empty()) {  // all kept: block copies, then the fields are fixed where they landed
      src.append(out, 0, n, finish);
    } else {
      for (size_t k = 0; k < n; ++k) {
        if (keep[k]) finish(out.emplace_back(src.list()[k]));
        if ((k + 1) % ListDrain<E>::kBlock == 0) src.passed(k + 1);
      }
    }
  }
}

void mergePoints(ObjData& obj, const MergeContext& m) {
  reserveHuge(obj.points, m.outs.back().point);
  reserveHuge(obj.pointIndices, m.outs.back().pointIndex);
  for (size_t i = 0; i < m.chunks.size(); ++i) {
    Chunk& c = m.chunks[i];
    auto finish = [&](PointSet& s) {
      s.state = resolveState(s.state, m.remaps[i]);
      s.loc.line += m.bases[i].line;
    };
    if (i == 0) {  // in place
      if (firstChunkFinal(m)) continue;
      size_t w = 0, wi = 0;
      for (size_t k = 0; k < obj.points.size(); ++k) {
        if (!kept(c.pointKeep, k)) continue;
        PointSet s = obj.points[k];
        std::memmove(obj.pointIndices.data() + wi, obj.pointIndices.data() + s.firstIndex,
                     s.count * sizeof(int32_t));
        s.firstIndex = uint32_t(wi);
        wi += s.count;
        finish(s);
        obj.points[w++] = s;
      }
      obj.points.resize(w);
      obj.pointIndices.resize(wi);
      continue;
    }
    for (size_t k = 0; k < c.points.size(); ++k) {
      if (!kept(c.pointKeep, k)) continue;
      PointSet s = c.points[k];
      const int32_t* from = c.pointIndices.data() + s.firstIndex;
      s.firstIndex = uint32_t(obj.pointIndices.size());
      obj.pointIndices.insert(obj.pointIndices.end(), from, from + s.count);
      finish(s);
      obj.points.push_back(s);
    }
    freeList(c.points);
    freeList(c.pointIndices);
  }
}

// Counted faces of all chunks, by final material, and their used positions.
void mergeCounted(ObjData& obj, std::vector<Chunk>& chunks, const std::vector<Remap>& remaps,
                  size_t positions) {
  ObjData::CountedFaces& out = obj.counted;
  for (size_t i = 0; i < chunks.size(); ++i) {
    Chunk& c = chunks[i];
    if (!c.countedFaces) continue;
    if (out.triangles.empty()) {
      out.triangles.assign(obj.materialNames.size() + 1, 0);
      out.trianglesWithoutTexcoords.assign(obj.materialNames.size() + 1, 0);
      out.positionsUsed.assign((positions + 63) / 64, 0);
    }
    out.faces += c.countedFaces;
    for (size_t slot = 0; slot < c.countedTriangles.size(); ++slot) {
      const int32_t m = slot == 0   ? remaps[i].inherited.material
                        : slot == 1 ? -1
                                    : remaps[i].material[slot - 2];
      out.triangles[size_t(m + 1)] += c.countedTriangles[slot];
      out.trianglesWithoutTexcoords[size_t(m + 1)] += c.countedWithoutVt[slot];
    }
    // Every counted index is below `positions` (checked before the merge).
    const size_t words = std::min(c.countedUsed.size(), out.positionsUsed.size());
    for (size_t w = 0; w < words; ++w) out.positionsUsed[w] |= c.countedUsed[w];
    freeList(c.countedUsed);
  }
}

template <class F>
void forChunks(size_t n, int threads, F&& f) {
  if (n == 1 || threads == 1) {
    for (size_t i = 0; i < n; ++i) f(i);
    return;
  }
  // Never ask TBB for more threads than the machine has (the chunking stays as requested).
  int cores = tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads > 0 ? std::min(threads, cores) : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(
        size_t(0), n, [&](size_t i) { f(i); }, tbb::simple_partitioner());
  });
}

// Statement boundaries: just after a newline that ends a non-continued line.
const char* nextBoundary(const char* target, const char* begin, const char* end) {
  if (target <= begin) return begin;
  const char* p = target;
  while (p < end) {
    const char* nl = static_cast<const char*>(std::memchr(p, '\n', size_t(end - p)));
    if (!nl) return end;
    const char* q = nl;
    while (q > begin && (q[-1] == ' ' || q[-1] == '\t' || q[-1] == '\r')) --q;
    if (q > begin && q[-1] == '\\' && q[-1] != '\n') {
      p = nl + 1;
      continue;
    }
    return nl + 1;
  }
  return end;
}

// ---- call (§1.3, §5 item 19) -----------------------------------------------------------------
// `call file.obj [args]` is textual inclusion: before chunking, every executed call statement is
// followed in one expanded buffer by the called file's text (with `$n` substituted, its own calls
// expanded recursively). Numbering and state then continue into and out of the called file by
// construction, and the chunked parse stays independent of the thread count. `segments` maps the
// expanded buffer's lines back to (file, line) for SourceLocs and diagnostics. Text without any
// `call` never gets here (the parse notes `call` and only then expands and parses again).

constexpr int kMaxCallDepth = 16;  // called files nested below the OBJ itself
// A file's first inclusion costs what it holds on disk; every later one copies it again, and
// nested repeats multiply (ten calls of a file that makes ten calls of another ...: a "call
// bomb" of a few lines expands without bound). Repeated inclusions may add up to this much.
constexpr size_t kMaxRepeatedCallBytes = size_t(256) << 20;
size_t gRepeatedCallBytes = kMaxRepeatedCallBytes;  // setObjRepeatedCallLimitForTesting

struct CallSegment {
  uint32_t outLine;   // first expanded line of the segment (1-based)
  uint32_t file;      // ObjData::files index
  uint32_t fileLine;  // its line in that file
};

struct CallExpansion {
  std::string text;
  std::vector<CallSegment> segments;  // sorted by outLine
  std::vector<std::string> files;     // becomes ObjData::files
  struct Diag {
    uint32_t file, line, column;
    std::string message;
    std::string category = "obj-call";
  };
  std::vector<Diag> diags;
};

// Expanded line -> place in its file. Queries in increasing order hit the cached segment.
class LineMapper {
 public:
  explicit LineMapper(const std::vector<CallSegment>& s) : s_(s) {}
  SourceLoc operator()(uint32_t line) {
    if (s_.empty()) return {0, line};
    if (s_[cur_].outLine > line || (cur_ + 1 < s_.size() && s_[cur_ + 1].outLine <= line)) {
      auto it = std::upper_bound(s_.begin(), s_.end(), line,
                                 [](uint32_t l, const CallSegment& g) { return l < g.outLine; });
      cur_ = it == s_.begin() ? 0 : size_t(it - s_.begin()) - 1;
    }
    const CallSegment& g = s_[cur_];
    return {g.file, line >= g.outLine ? g.fileLine + (line - g.outLine) : line};
  }

 private:
  const std::vector<CallSegment>& s_;
  size_t cur_ = 0;
};

class CallExpander {
 public:
  explicit CallExpander(CallExpansion& x) : x_(x) {}

  void run(std::string_view text, std::string_view fileName) {
    namespace fs = std::filesystem;
    x_.files.emplace_back(fileName);
    fs::path top(fileName);
    std::string id = identity(top);
    fileIndex_.emplace(id, 0);
    chain_.push_back(id);
    expand(text, 0, top.parent_path(), 0);
  }

 private:
  CallExpansion& x_;
  uint32_t outLine_ = 1;            // expanded line of the next appended text
  std::vector<std::string> chain_;  // files being read, outermost first (recursion guard)
  std::unordered_map<std::string, uint32_t> fileIndex_;
  size_t repeatedBytes_ = 0;  // text of files included more than once (kMaxRepeatedCallBytes)
  bool repeatLimitWarned_ = false;

  static std::string identity(const std::filesystem::path& p) {
    std::error_code ec;
    std::filesystem::path c = std::filesystem::weakly_canonical(p, ec);
    return (ec ? p.lexically_normal() : c).string();
  }

  // Appends text that starts at `fileLine` of `file` (always at the start of a line).
  void append(std::string_view s, uint32_t file, uint32_t fileLine) {
    if (s.empty()) return;
    if (!x_.segments.empty() && x_.segments.back().outLine == outLine_)
      x_.segments.back() = {outLine_, file, fileLine};
    else
      x_.segments.push_back({outLine_, file, fileLine});
    x_.text.append(s);
    outLine_ += uint32_t(std::count(s.begin(), s.end(), '\n'));
  }
  void newline() {
    x_.text.push_back('\n');
    ++outLine_;
  }

  void warn(uint32_t file, std::string_view text, const char* stmt, uint32_t line, const char* at,
            std::string message, std::string category = "obj-call") {
    auto pos = lex::locate(text.data(), stmt, line, at);
    x_.diags.push_back({file, pos.line, pos.column, std::move(message), std::move(category)});
  }

  void expand(std::string_view text, uint32_t file, const std::filesystem::path& dir, int depth) {
    const char* b = text.data();
    const char* e = b + text.size();
    const char* p = b;
    const char* piece = b;  // start of the text not appended yet
    uint32_t line = 1, pieceLine = 1;
    while (p < e) {
      uint32_t physical = 1;
      bool unterminated = false;
      const char* le = lex::logicalLineEnd(p, e, physical, unterminated);
      const char* next = le < e ? le + 1 : e;
      const char* q = p;
      std::string_view kw = lex::nextToken(q, le);
      if (unterminated && (kw == "call" || depth > 0)) {
        // The file's end closes the statement (the parser would join the next file's text).
        warn(file, text, p, line, le, "line continuation '\\' at end of file", "obj-syntax");
      }
      if (kw == "call") {
        append({piece, size_t(next - piece)}, file, pieceLine);
        if (next == e && (e == b || e[-1] != '\n')) newline();
        if (unterminated) newline();  // an empty line ends the continuation
        call(text, file, kw.data(), q, le, line, dir, depth);
        piece = next;
        pieceLine = line + physical;
      } else if (unterminated && depth > 0) {
        append({piece, size_t(next - piece)}, file, pieceLine);
        if (e[-1] != '\n') newline();
        newline();
        piece = next;
        pieceLine = line + physical;
      }
      line += physical;
      p = next;
    }
    append({piece, size_t(e - piece)}, file, pieceLine);
    if (depth > 0 && piece < e && e[-1] != '\n') newline();
  }

  // Executes the call statement starting at `stmt` (arguments in [args, le)).
  void call(std::string_view text, uint32_t file, const char* stmt, const char* args,
            const char* le, uint32_t line, const std::filesystem::path& dir, int depth) {
    namespace fs = std::filesystem;
    std::vector<std::string_view> toks;
    lex::tokenize(args, le, toks);
    auto fail = [&](const char* at, std::string message) {
      warn(file, text, stmt, line, at, std::move(message));
    };
    if (toks.empty()) return fail(stmt, "'call' without a file name ignored");
    // §4.10: one pair of double quotes may group a name with blanks; `\` -> `/`.
    size_t nameToks = 1;
    std::string name(toks[0]);
    if (name.size() > 1 && name.front() == '"' && name.back() == '"') {
      name = name.substr(1, name.size() - 2);
    } else if (name.front() == '"') {
      while (nameToks < toks.size() && toks[nameToks - 1].back() != '"') ++nameToks;
      name = lex::join(toks, 0, nameToks);
      name.erase(0, 1);
      if (!name.empty() && name.back() == '"') name.pop_back();
    }
    std::replace(name.begin(), name.end(), '\\', '/');
    const char* at = toks[0].data();
    std::string ext = lex::toLower(fs::path(name).extension().string());
    if (ext == ".mod")
      return fail(at, fmt::format("'call {}': .mod files (binary, undocumented) cannot be read; "
                                  "skipped (§1.3)",
                                  name));
    if (ext != ".obj")
      return fail(at, fmt::format("'call {}': the called file must be a .obj file (the extension "
                                  "is mandatory, §1.3); skipped",
                                  name));
    if (depth >= kMaxCallDepth)
      return fail(at, fmt::format("'call {}': calls nested deeper than {} files; skipped", name,
                                  kMaxCallDepth));
    // Relative to the calling file's directory, then its base name there (§4.10).
    fs::path written(name), found;
    std::error_code ec;
    for (const fs::path& cand :
         {written.is_absolute() ? written : dir / written, dir / written.filename()}) {
      if (fs::is_regular_file(cand, ec)) {
        found = cand.lexically_normal();
        break;
      }
    }
    if (found.empty())
      return fail(at, fmt::format("called file '{}' not found; statement skipped", name));
    std::string id = identity(found);
    if (std::find(chain_.begin(), chain_.end(), id) != chain_.end())
      return fail(at, fmt::format("'call {}': file is already being read (recursive call); "
                                  "skipped",
                                  name));
    std::string body;
    {
      std::ifstream in(found, std::ios::binary);
      std::ostringstream s;
      s << in.rdbuf();
      if (!in && !in.eof())
        return fail(at, fmt::format("cannot read called file '{}'; skipped", found.string()));
      body = s.str();
    }
    if (fileIndex_.count(id) && (repeatedBytes_ += body.size()) > gRepeatedCallBytes) {
      if (repeatLimitWarned_) return;
      repeatLimitWarned_ = true;
      return fail(at, fmt::format("'call {}': files called more than once add up to over {} "
                                  "bytes of text; this and every later repeated call skipped",
                                  name, gRepeatedCallBytes));
    }
    auto [it, inserted] = fileIndex_.try_emplace(id, uint32_t(x_.files.size()));
    if (inserted) x_.files.push_back(found.string());
    const uint32_t callee = it->second;
    std::vector<std::string_view> argv(toks.begin() + ptrdiff_t(nameToks), toks.end());
    body =
        substitute(lex::stripBom(body), argv, callee, fmt::format("{}:{}", x_.files[file], line));
    chain_.push_back(id);
    expand(body, callee, found.parent_path(), depth + 1);
    chain_.pop_back();
  }

  // Shell-style `$n` (n = 1, 2, ... a run of digits) -> the call's n-th argument, or nothing
  // (warned once per call); `$0`, `$` before anything else stay as written (§1.3).
  std::string substitute(std::string_view body, const std::vector<std::string_view>& argv,
                         uint32_t file, const std::string& site) {
    std::string out;
    out.reserve(body.size());
    bool warned = false;
    size_t i = 0;
    while (i < body.size()) {
      size_t dollar = body.find('$', i);
      if (dollar == std::string_view::npos) break;
      size_t d = dollar + 1, n = 0;
      while (d < body.size() && d - dollar <= 9 && unsigned(body[d] - '0') <= 9)
        n = n * 10 + size_t(body[d++] - '0');
      if (d == dollar + 1 || n == 0) {
        out.append(body.substr(i, d - i));
        i = d;
        continue;
      }
      out.append(body.substr(i, dollar - i));
      if (n <= argv.size()) {
        out.append(argv[n - 1]);
      } else if (!warned) {
        warned = true;
        const char* b = body.data();
        auto pos = lex::locate(b, b, 1, b + dollar);
        x_.diags.push_back({file, pos.line, pos.column,
                            fmt::format("'{}' has no argument in the call at {} ({} given); "
                                        "replaced by nothing",
                                        body.substr(dollar, d - dollar), site, argv.size())});
      }
      i = d;
    }
    out.append(body.substr(i));
    return out;
  }
};

}  // namespace

void setObjChunkSizeForTesting(size_t bytes) { gChunkSize = std::max<size_t>(bytes, 1); }

void setObjRepeatedCallLimitForTesting(size_t bytes) {
  gRepeatedCallBytes = bytes ? bytes : kMaxRepeatedCallBytes;
}

namespace {

// Parses `text` (BOM stripped). Without `calls`, a `call` statement stops after the chunk parse
// with *needCalls set and nothing reported; with `calls` (the expanded text), lines and
// diagnostics are mapped back to the files they came from. In count mode
// (!options.storeFaces), a counted face with an index beyond the final counts stops the parse
// the same way with *needStore set: only stored faces can be validated and dropped.
ObjData parseBuffer(std::string_view text, std::string_view fileName, Diagnostics& diagnostics,
                    const ObjParseOptions& options, const CallExpansion* calls, bool* needCalls,
                    bool* needStore) {
  const char* tb = text.data();
  const char* te = tb + text.size();
  int threads = options.threads;
  if (threads <= 0) threads = tbb::this_task_arena::max_concurrency();

  size_t nChunks = 1;
  if (threads > 1 && text.size() >= 2 * gChunkSize)
    nChunks = std::min<size_t>(size_t(threads), text.size() / gChunkSize);
  std::vector<Chunk> chunks(nChunks);
  {
    const char* prev = tb;
    for (size_t i = 0; i < nChunks; ++i) {
      const char* b = prev;
      const char* e =
          i + 1 == nChunks ? te : nextBoundary(tb + text.size() * (i + 1) / nChunks, tb, te);
      e = std::max(e, b);
      chunks[i].begin = b;
      chunks[i].end = e;
      chunks[i].countFaces = !options.storeFaces;
      chunks[i].releaseText = options.textIsFileMapping;
      prev = e;
    }
  }
  forChunks(nChunks, threads,
            [&](size_t i) { ChunkParser(tb, te, chunks[i], calls != nullptr).run(); });
  if (!calls) {
    for (const Chunk& c : chunks) {
      if (c.sawCall) {
        *needCalls = true;
        return {};
      }
    }
  }

  // Prefix sums of the per-chunk counts.
  std::vector<Bases> bases(nChunks + 1);
  for (size_t i = 0; i < nChunks; ++i) {
    const Chunk& c = chunks[i];
    bases[i + 1] = {bases[i].pos + c.positions.size(), bases[i].vt + c.texcoords.size(),
                    bases[i].vn + c.normals.size(), bases[i].vp + c.params.size(),
                    bases[i].line + c.lineCount};
  }
  const Bases& tot = bases[nChunks];
  const size_t counts[3] = {tot.pos, tot.vt, tot.vn};
  for (const Chunk& c : chunks) {
    if (c.countedLimit[0] > counts[0] || c.countedLimit[1] > counts[1] ||
        c.countedLimit[2] > counts[2]) {
      *needStore = true;
      return {};
    }
  }
  forChunks(nChunks, threads, [&](size_t i) { resolveChunk(chunks[i], bases[i], counts, tb); });

  ObjData obj;
  obj.files.emplace_back(fileName);
  obj.groupSets.push_back({"default"});

  // Name tables and state inheritance, in chunk order (first-use order as for one chunk).
  std::unordered_map<std::string, int32_t> matIndex, objIndex;
  std::map<std::vector<std::string>, int32_t> groupIndex{{{"default"}, 0}};
  std::vector<Remap> remaps(nChunks);
  ElementState state;  // file start: no material, s off, group default, no object
  uint32_t mtllibBase = 0;
  for (size_t i = 0; i < nChunks; ++i) {
    Chunk& c = chunks[i];
    Remap& r = remaps[i];
    for (size_t k = 0; k < c.materials.names.size(); ++k) {
      auto [it, ins] =
          matIndex.try_emplace(c.materials.names[k], int32_t(obj.materialNames.size()));
      if (ins) {
        obj.materialNames.push_back(c.materials.names[k]);
        obj.materialNameLocs.push_back({0, c.materials.locs[k].line + bases[i].line});
      }
      r.material.push_back(it->second);
    }
    for (auto& name : c.objects.names) {
      auto [it, ins] = objIndex.try_emplace(name, int32_t(obj.objectNames.size()));
      if (ins) obj.objectNames.push_back(name);
      r.object.push_back(it->second);
    }
    for (auto& set : c.groups.sets) {
      auto [it, ins] = groupIndex.try_emplace(set, int32_t(obj.groupSets.size()));
      if (ins) obj.groupSets.push_back(set);
      r.group.push_back(it->second);
    }
    r.inherited = state;
    state = resolveState(c.state, r);
    for (auto& lib : c.libraries) {
      obj.materialLibraries.push_back(lib);
      obj.materialLibraries.back().loc.line += bases[i].line;
      obj.materialLibraries.back().statement += mtllibBase;
    }
    mtllibBase += c.mtllibStatements;
    for (auto& raw : c.raws) {
      obj.unrenderedStatements.push_back(std::move(raw));
      obj.unrenderedStatements.back().loc.line += bases[i].line;
    }
  }
  mergeCounted(obj, chunks, remaps, tot.pos);

  // Output offsets of the kept elements. Corners keep file order (faces and lines interleaved).
  std::vector<Out> outs(nChunks + 1);
  bool anyColor = false;
  for (size_t i = 0; i < nChunks; ++i) {
    const Chunk& c = chunks[i];
    const Out& o = outs[i];
    outs[i + 1] = {o.face + c.keptFaces, o.line + c.keptLines,
                   o.corner + c.corners.size() - c.droppedCornerCount, o.point + c.keptPoints,
                   o.pointIndex + c.pointIndices.size() - c.droppedPointIndexCount};
    anyColor |= c.anyColor;
  }
  // The first chunk's lists become the result (it reserved room for the whole file); later
  // chunks are appended in order. Each kind of list is one task, so the copies run in parallel
  // without ever value-initialising (touching) memory twice.
  {
    Chunk& c = chunks[0];
    obj.positions = std::move(c.positions);
    obj.weights = std::move(c.weights);
    obj.hasVertexColor = std::move(c.hasColor);
    obj.vertexColors = std::move(c.colors);
    obj.texcoords = std::move(c.texcoords);
    obj.normals = std::move(c.normals);
    obj.paramVertices = std::move(c.params);
    obj.corners = std::move(c.corners);
    obj.faces = std::move(c.faces);
    obj.lines = std::move(c.lines);
    obj.points = std::move(c.points);
    obj.pointIndices = std::move(c.pointIndices);
  }
  const MergeContext m{chunks, bases, remaps, outs};
  const std::function<void()> tasks[] = {
      [&] { mergeVertices(obj, m, anyColor); }, [&] { mergeCorners(obj.corners, m); },
      [&] { mergeElements(obj.faces, &Chunk::faces, &Chunk::faceKeep, &Out::face, m); },
      [&] {
        mergeElements(obj.lines, &Chunk::lines, &Chunk::lineKeep, &Out::line, m);
        mergePoints(obj, m);
      }};
  forChunks(std::size(tasks), nChunks == 1 ? 1 : threads, [&](size_t k) { tasks[k](); });

  if (calls) {
    // Expanded lines -> (file, line) of the file each element came from (§1.3).
    obj.files = calls->files;
    LineMapper map(calls->segments);
    auto fix = [&](SourceLoc& loc) { loc = map(loc.line); };
    for (Face& f : obj.faces) fix(f.loc);
    for (Polyline& l : obj.lines) fix(l.loc);
    for (PointSet& pt : obj.points) fix(pt.loc);
    for (SourceLoc& loc : obj.materialNameLocs) fix(loc);
    for (auto& lib : obj.materialLibraries) fix(lib.loc);
    for (RawStatement& r : obj.unrenderedStatements) fix(r.loc);
  }

  // Parse warnings of all chunks, then index warnings (same order for any chunk count).
  std::string file(fileName);
  std::optional<LineMapper> map;
  if (calls) map.emplace(calls->segments);
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 0; i < nChunks; ++i) {
      for (auto& d : pass == 0 ? chunks[i].diags : chunks[i].mergeDiags) {
        const uint32_t line = d.line + bases[i].line;
        if (map) {
          SourceLoc loc = (*map)(line);
          diagnostics.warn(calls->files[loc.file], int(loc.line), int(d.column),
                           std::move(d.message), d.category);
        } else {
          diagnostics.warn(file, int(line), int(d.column), std::move(d.message), d.category);
        }
      }
    }
  }
  return obj;
}

}  // namespace

ObjData parseObjText(std::string_view input, std::string_view fileName, Diagnostics& diagnostics,
                     int threads) {
  ObjParseOptions options;
  options.threads = threads;
  return parseObjText(input, fileName, diagnostics, options);
}

namespace {

ObjData parseObjTextQuoting(std::string_view input, std::string_view fileName,
                            Diagnostics& diagnostics, const ObjParseOptions& options);

// Whether anything in the file was an OBJ statement (geometry, grouping, materials, or a
// statement kept as written); an empty file counts as one.
bool anyObjStatement(const ObjData& o) {
  return !o.positions.empty() || !o.texcoords.empty() || !o.normals.empty() ||
         !o.paramVertices.empty() || !o.faces.empty() || !o.lines.empty() ||
         !o.pointIndices.empty() || !o.materialLibraries.empty() || !o.materialNames.empty() ||
         !o.objectNames.empty() || o.groupSets.size() > 1 || o.counted.faces > 0 ||
         !o.unrenderedStatements.empty();
}

}  // namespace

ObjData parseObjText(std::string_view input, std::string_view fileName, Diagnostics& diagnostics,
                     const ObjParseOptions& options) {
  Diagnostics local;
  ObjData obj = parseObjTextQuoting(input, fileName, local, options);
  if (anyObjStatement(obj) || local.empty()) {
    diagnostics.merge(local);
    return obj;
  }
  // Not an OBJ file at all (/etc/passwd, a binary file): one warning that quotes none of its
  // text (README, Security).
  diagnostics.warn(fileName, 0, 0,
                   fmt::format("not an OBJ file: none of its lines is an OBJ statement; its "
                               "content is not shown ({} line(s) not understood)",
                               local.warningCount()),
                   "obj-not-obj");
  return obj;
}

namespace {

ObjData parseObjTextQuoting(std::string_view input, std::string_view fileName,
                            Diagnostics& diagnostics, const ObjParseOptions& options) {
  std::string_view text = lex::stripBom(input);
  ObjParseOptions storing = options;
  storing.storeFaces = true;
  bool needCalls = false, needStore = false;
  ObjData obj = parseBuffer(text, fileName, diagnostics, options, nullptr, &needCalls, &needStore);
  if (needStore)
    obj = parseBuffer(text, fileName, diagnostics, storing, nullptr, &needCalls, &needStore);
  if (!needCalls) return obj;
  // §1.3: the text has `call` statements: expand them (single-threaded, files are read here)
  // and parse the expanded text. Warnings of the expansion come first.
  CallExpansion calls;
  CallExpander(calls).run(text, fileName);
  for (auto& d : calls.diags)
    diagnostics.warn(calls.files[d.file], int(d.line), int(d.column), std::move(d.message),
                     d.category);
  ObjParseOptions expanded = options;
  expanded.textIsFileMapping = false;  // the expanded text is ordinary memory
  storing.textIsFileMapping = false;
  needStore = false;
  obj = parseBuffer(calls.text, fileName, diagnostics, expanded, &calls, nullptr, &needStore);
  if (needStore)
    obj = parseBuffer(calls.text, fileName, diagnostics, storing, &calls, nullptr, &needStore);
  return obj;
}

}  // namespace

ObjData parseObjFile(const std::filesystem::path& path, Diagnostics& diagnostics, int threads) {
  ObjParseOptions options;
  options.threads = threads;
  return parseObjFile(path, diagnostics, options);
}

ObjData parseObjFile(const std::filesystem::path& path, Diagnostics& diagnostics,
                     ObjParseOptions options) {
  options.textIsFileMapping = false;
  // O_NONBLOCK: opening a FIFO must not wait for a writer; anything but a regular file is
  // refused (a FIFO or device would block or never end).
  int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw LoadError(fmt::format("cannot open OBJ file '{}'", path.string()));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw LoadError(
        fmt::format("cannot read OBJ file '{}'{}", path.string(),
                    S_ISDIR(st.st_mode) ? ": it is a directory" : ": not a regular file"));
  }
  size_t size = size_t(st.st_size);
  if (size == 0) {
    ::close(fd);
    return parseObjText({}, path.string(), diagnostics, options);
  }
  // Not MAP_POPULATE: the parse maps the text in stretch by stretch (ChunkParser::mapText) and
  // drops what it has read, so that the whole file is never resident at once.
  void* map = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  if (map == MAP_FAILED) {
    // not mappable (pipe, special file): read it
    std::string buf;
    char tmp[1 << 16];
    ssize_t n;
    while ((n = ::read(fd, tmp, sizeof tmp)) > 0) buf.append(tmp, size_t(n));
    ::close(fd);
    if (n < 0) throw LoadError(fmt::format("cannot read OBJ file '{}'", path.string()));
    return parseObjText(buf, path.string(), diagnostics, options);
  }
  ::close(fd);
  ::madvise(map, size, MADV_SEQUENTIAL);
  ObjData obj;
  try {
    options.textIsFileMapping = true;
    obj = parseObjText({static_cast<const char*>(map), size}, path.string(), diagnostics, options);
  } catch (...) {
    ::munmap(map, size);
    throw;
  }
  ::munmap(map, size);
  return obj;
}

}  // namespace illum
