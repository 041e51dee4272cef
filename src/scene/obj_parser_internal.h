// Private to the OBJ reader (obj_parser.cpp, obj_chunk_parser.cpp, obj_merge.cpp, obj_call.cpp):
// the per-chunk lists of the chunked parse and the steps that make and merge them.
//
// Design (DESIGN.md §11): the buffer is cut into chunks at statement boundaries; every chunk is
// parsed independently into its own lists with chunk-local numbering (relative indices are kept
// relative to the chunk's own vertex counts, state the chunk did not set is "inherit"), then a
// merge step resolves everything with prefix sums. A single chunk goes through exactly the same
// code, so the result cannot depend on the thread count.
#pragma once

#include <sys/mman.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "core/diagnostics.h"
#include "scene/obj_data.h"

namespace illum::objparse {

constexpr int32_t kInherit = INT32_MIN;   // state not set inside this chunk
constexpr int32_t kBadIndex = INT32_MIN;  // relative index that reached before the first entry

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
  // Keyed by the names sorted: `g` lists memberships, so `g front cube` and `g cube front` are
  // one set (obj-mtl-spec.md §1.9), kept as first written.
  std::map<std::vector<std::string>, int32_t> index{{{"default"}, 0}};
  int32_t intern(const std::vector<std::string>& set) {
    std::vector<std::string> key = set;
    std::sort(key.begin(), key.end());
    auto [it, inserted] = index.try_emplace(std::move(key), int32_t(sets.size()));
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
  // ZBrush `#MRGB` comment blocks: one colour per vertex in file order (obj-mtl-spec.md §4.7),
  // applied to the vertices after the merge (applyVertexColors, obj_parser.cpp).
  std::vector<Vec3f> mrgb;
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
  std::optional<ObjData::FarVertex> farVertex;  // the chunk's first, numbered locally
  std::vector<LocalDiag> diags;
  // Past kKeptPerCategory of a category (core/diagnostics.h) the chunk only counts them: the
  // merge passes the counts on after the chunk's kept ones, which keeps the same ones for any
  // chunk count.
  std::map<std::string, size_t, std::less<>> diagsPerCategory, foldedDiags;
  std::vector<LocalDiag> mergeDiags;  // index validation, filled in the merge step
  size_t mergeFolded = 0;             // the merge's "obj-index" ones past the cap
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
  // ObjParseOptions::recordCountedTriangles: counted triangles' absolute position indices, while
  // countedOnlyPlainTriangles (no face with vn or more corners was counted).
  bool recordTriangles = false;
  bool countedOnlyPlainTriangles = true;
  std::vector<uint32_t> countedCorners;
  uint32_t countedLimit[3] = {0, 0, 0};

  // merge bookkeeping (keep lists empty = every element kept)
  std::vector<uint8_t> faceKeep, lineKeep, pointKeep;
  size_t keptFaces = 0, keptLines = 0, keptPoints = 0;
  std::vector<std::pair<uint32_t, uint32_t>> droppedCorners;  // (first, count), sorted
  size_t droppedCornerCount = 0, droppedPointIndexCount = 0;
};

// The big lists are written once, front to back. Transparent huge pages turn that into one page
// fault per 2 MiB instead of one per 4 KiB (only a hint: ignored where THP is off).
inline void adviseHugePages(const void* data, size_t bytes) {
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

// Runs f(0) ... f(n - 1), on up to `threads` threads (0 = all cores).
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

// Parses the chunk [c.begin, c.end) of the text [textBegin, textEnd) into `c`
// (obj_chunk_parser.cpp). callsExpanded: the text went through expandCalls, so `call` statements
// were executed.
void parseChunk(const char* textBegin, const char* textEnd, Chunk& c, bool callsExpanded);

// Resolves the parsed chunks against each other and merges them into `obj` (obj_merge.cpp):
// vertex lists, elements (invalid ones dropped, with a message in Chunk::mergeDiags), name
// tables, state, libraries and raw statements, with lines counted from the start of the text.
// lineBases[i] receives the line before chunk i's first. Returns false, with `obj` untouched,
// when a counted face (Chunk::countFaces) has an index beyond the final counts: only stored
// faces can be validated and dropped, so the caller parses again storing them.
bool mergeChunks(std::vector<Chunk>& chunks, const char* textBegin, int threads, ObjData& obj,
                 std::vector<uint32_t>& lineBases);

// ---- call (§1.3, §5 item 19) -----------------------------------------------------------------
// `call file.obj [args]` is textual inclusion: before chunking, every executed call statement is
// followed in one expanded buffer by the called file's text (with `$n` substituted, its own calls
// expanded recursively). Numbering and state then continue into and out of the called file by
// construction, and the chunked parse stays independent of the thread count. `segments` maps the
// expanded buffer's lines back to (file, line) for SourceLocs and diagnostics. Text without any
// `call` never gets there (the parse notes `call` and only then expands and parses again).

struct CallSegment {
  uint32_t outLine;   // first expanded line of the segment (1-based)
  uint32_t file;      // ObjData::files index
  uint32_t fileLine;  // its line in that file
};

// One `$n` replaced by its argument: on `line`, the columns [outStart, outEnd) of the text as
// substituted hold what the file has at [srcStart, srcEnd) (1-based byte columns).
struct Substitution {
  uint32_t line, outStart, outEnd, srcStart, srcEnd;
};
// The column, in the file as written, of `column` on `line` of substituted text (`subs` sorted
// by line, then outStart): inside an argument, its `$n`; after one, shifted by its length.
uint32_t writtenColumn(const std::vector<Substitution>& subs, uint32_t line, uint32_t column);

struct CallExpansion {
  std::string text;
  std::vector<CallSegment> segments;        // sorted by outLine
  std::vector<Substitution> substitutions;  // lines are expanded lines, sorted
  std::vector<std::string> files;           // becomes ObjData::files
  struct Diag {
    uint32_t file, line, column;
    std::string message;
    std::string category = "obj-call";
    uint32_t outLine = 0;  // where it falls in the expanded text (warnings go in line order)
  };
  std::vector<Diag> diags;
};

// Expands the calls of `text` (the file `fileName`, BOM stripped), reading the called files
// relative to the calling file's directory, only inside `allowedRoots` (empty: anywhere;
// obj_call.cpp).
CallExpansion expandCalls(std::string_view text, std::string_view fileName,
                          const std::vector<std::filesystem::path>& allowedRoots);

// The message of a file read as OBJ with no OBJ statement (its content is not shown).
extern const char* const kNotObjMessage;
// Whether a called file's text (BOM stripped) is an OBJ file, parsed on its own: it has an OBJ
// statement, or an element whose indices reach outside it (into the calling file's vertices).
// `local` receives the standalone parse's warnings (obj_parser.cpp).
bool isObjText(std::string_view text, std::string_view fileName, Diagnostics& local);

}  // namespace illum::objparse
