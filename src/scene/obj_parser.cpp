// OBJ reader, entry points (obj_parser.h). The text is cut into chunks at statement boundaries,
// one per thread; each is parsed on its own (obj_chunk_parser.cpp) and the chunks are merged
// (obj_merge.cpp), so that the result never depends on the thread count (obj_parser_internal.h).
// Text with `call` statements is expanded first (obj_call.cpp) and parsed again.
#include "scene/obj_parser.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <optional>

#include "core/mapped_file.h"
#include "scene/model.h"
#include "scene/obj_parser_internal.h"
#include "scene/text_lexer.h"

namespace illum {
using namespace objparse;

namespace {

size_t gChunkSize = size_t(1) << 20;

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

// The `#MRGB` colours (in vertex order) on the vertices that have no `v x y z r g b` colour of
// their own, then one warning when only some vertices have a colour: the others are white
// (obj-mtl-spec.md §4.7: tinyobjloader drops every colour then; either is defensible, so say it).
void applyVertexColors(ObjData& obj, const std::vector<Vec3f>& mrgb, const std::string& file,
                       Diagnostics& diagnostics) {
  const size_t n = obj.positions.size();
  if (n == 0 || obj.hasVertexColor.size() != n) return;
  if (!mrgb.empty()) {
    if (obj.vertexColors.size() != n) obj.vertexColors.assign(n, Vec3f(1.0f));
    for (size_t i = 0; i < std::min(n, mrgb.size()); ++i)
      if (!obj.hasVertexColor[i]) obj.vertexColors[i] = mrgb[i], obj.hasVertexColor[i] = 1;
    if (mrgb.size() > n)
      diagnostics.warn(file, 0, 0,
                       fmt::format("{} '#MRGB' colours for {} vertices: the last {} are unused",
                                   mrgb.size(), n, mrgb.size() - n),
                       "obj-mrgb");
  }
  if (obj.vertexColors.empty()) return;
  size_t without = 0;
  for (uint8_t has : obj.hasVertexColor) without += has == 0;
  if (without > 0)
    diagnostics.warn(file, 0, 0,
                     fmt::format("{} of {} vertices have no colour ('v x y z r g b' or '#MRGB' "
                                 "on the others): they are white",
                                 without, n),
                     "obj-vertex-colour");
}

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
      chunks[i].recordTriangles = !options.storeFaces && options.recordCountedTriangles;
      chunks[i].releaseText = options.textIsFileMapping;
      prev = e;
    }
  }
  forChunks(nChunks, threads, [&](size_t i) { parseChunk(tb, te, chunks[i], calls != nullptr); });
  if (!calls) {
    for (const Chunk& c : chunks) {
      if (c.sawCall) {
        *needCalls = true;
        return {};
      }
    }
  }

  ObjData obj;
  obj.files.emplace_back(fileName);
  std::vector<uint32_t> lineBases;
  std::vector<Vec3f> mrgb;  // (the chunks' lists go with the merge)
  for (const Chunk& c : chunks) mrgb.insert(mrgb.end(), c.mrgb.begin(), c.mrgb.end());
  if (!mergeChunks(chunks, tb, threads, obj, lineBases)) {
    *needStore = true;
    return {};
  }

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
    if (obj.firstFarVertex) fix(obj.firstFarVertex->loc);
  }

  // The warnings in reading order (hostile-input hunt, m8): by line of the (expanded) text,
  // and on one line the call's, then the parse's, then the index checks' (stable, so the same
  // order for any chunk count). The chunks' folded counts follow: each category keeps its first
  // kKeptPerCategory in line order whichever chunks they come from.
  struct Pending {
    uint32_t line;  // in the text parsed
    const CallExpansion::Diag* call;
    LocalDiag* local;
  };
  std::vector<Pending> pending;
  if (calls)
    for (const CallExpansion::Diag& d : calls->diags) pending.push_back({d.outLine, &d, nullptr});
  for (int pass = 0; pass < 2; ++pass)
    for (size_t i = 0; i < nChunks; ++i)
      for (LocalDiag& d : pass == 0 ? chunks[i].diags : chunks[i].mergeDiags)
        pending.push_back({d.line + lineBases[i], nullptr, &d});
  std::stable_sort(pending.begin(), pending.end(),
                   [](const Pending& a, const Pending& b) { return a.line < b.line; });
  std::string file(fileName);
  std::optional<LineMapper> map;
  if (calls) map.emplace(calls->segments);
  for (const Pending& p : pending) {
    if (p.call) {
      const CallExpansion::Diag& d = *p.call;
      diagnostics.warn(calls->files[d.file], int(d.line), int(d.column), d.message, d.category);
    } else if (map) {
      SourceLoc loc = (*map)(p.line);
      diagnostics.warn(calls->files[loc.file], int(loc.line),
                       int(writtenColumn(calls->substitutions, p.line, p.local->column)),
                       std::move(p.local->message), p.local->category);
    } else {
      diagnostics.warn(file, int(p.line), int(p.local->column), std::move(p.local->message),
                       p.local->category);
    }
  }
  for (const Chunk& c : chunks) {
    for (const auto& [category, count] : c.foldedDiags) diagnostics.addFolded(category, count);
    diagnostics.addFolded("obj-index", c.mergeFolded);
  }
  applyVertexColors(obj, mrgb, file, diagnostics);
  return obj;
}

}  // namespace

void setObjChunkSizeForTesting(size_t bytes) { gChunkSize = std::max<size_t>(bytes, 1); }

ObjData parseObjText(std::string_view input, std::string_view fileName, Diagnostics& diagnostics,
                     int threads) {
  ObjParseOptions options;
  options.threads = threads;
  return parseObjText(input, fileName, diagnostics, options);
}

namespace {

// Whether anything in the file was an OBJ statement (geometry, grouping, materials, or a
// statement kept as written); an empty file counts as one.
bool anyObjStatement(const ObjData& o) {
  return !o.positions.empty() || !o.texcoords.empty() || !o.normals.empty() ||
         !o.paramVertices.empty() || !o.faces.empty() || !o.lines.empty() ||
         !o.pointIndices.empty() || !o.materialLibraries.empty() || !o.materialNames.empty() ||
         !o.objectNames.empty() || o.groupSets.size() > 1 || o.counted.faces > 0 ||
         !o.unrenderedStatements.empty();
}

ObjData parseObjTextQuoting(std::string_view input, std::string_view fileName,
                            Diagnostics& diagnostics, const ObjParseOptions& options);

}  // namespace

namespace objparse {

const char* const kNotObjMessage = "not an OBJ file: none of its lines is an OBJ statement";

bool isObjText(std::string_view text, std::string_view fileName, Diagnostics& local) {
  ObjParseOptions counting;
  counting.threads = 1;
  counting.storeFaces = false;
  bool needCalls = false, needStore = false;
  const ObjData obj = parseBuffer(text, fileName, local, counting, nullptr, &needCalls, &needStore);
  // A `call` statement, or a counted face beyond the file's own vertices, is OBJ too.
  if (needCalls || needStore || anyObjStatement(obj)) return true;
  for (const Diagnostic& d : local.all())
    if (d.category == "obj-index") return true;
  return false;
}

}  // namespace objparse

ObjData parseObjText(std::string_view input, std::string_view fileName, Diagnostics& diagnostics,
                     const ObjParseOptions& options) {
  Diagnostics local;
  ObjData obj = parseObjTextQuoting(input, fileName, local, options);
  keepOrReplace(diagnostics, local, anyObjStatement(obj), fileName, kNotObjMessage, "obj-not-obj");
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
  // and parse the expanded text; the expansion's warnings go in line order with the parse's.
  CallExpansion calls = expandCalls(text, fileName, options.allowedRoots);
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
  MappedFile file;
  switch (file.open(path)) {
    case MappedFile::Status::Ok:
      break;
    case MappedFile::Status::CannotOpen:
      throw LoadError(fmt::format("cannot open OBJ file '{}'", path.string()));
    case MappedFile::Status::Directory:
      throw LoadError(fmt::format("cannot read OBJ file '{}': it is a directory", path.string()));
    case MappedFile::Status::NotRegular:
      throw LoadError(fmt::format("cannot read OBJ file '{}': not a regular file", path.string()));
    case MappedFile::Status::ReadFailed:
      throw LoadError(fmt::format("cannot read OBJ file '{}'", path.string()));
  }
  // A mapping's pages are mapped in and dropped as the parse moves on (ObjParseOptions).
  options.textIsFileMapping = file.isMapping();
  return parseObjText(file.text(), path.string(), diagnostics, options);
}

}  // namespace illum
