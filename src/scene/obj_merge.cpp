// The OBJ reader's merge step: the chunks' lists, numbered locally, become one ObjData
// (obj_parser_internal.h). Indices are resolved with prefix sums of the chunks' counts and
// validated against the final counts; the first chunk's lists become the result and later chunks
// are appended (one task per kind of list), each list freed as it is copied.
#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <optional>

#include "core/page_release.h"
#include "scene/obj_parser_internal.h"
#include "scene/text_lexer.h"

namespace illum::objparse {
namespace {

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
  // What is wrong, then what is done: a bad vt or vn index costs the face only that attribute
  // (repairFace), whether the index is absolute or relative.
  const std::string wrong =
      !tok.empty() && tok[0] == '-'
          ? fmt::format("relative index {} in '{}' reaches before the first {}", tok, r.kw,
                        kind[r.comp])
          : fmt::format("index {} in '{}' is out of range ({} {} defined)", tok, r.kw, r.count,
                        kind[r.comp]);
  d.message = r.attributeOnly ? fmt::format("{}; the face keeps its positions without {}", wrong,
                                            r.comp == 1 ? "texture coordinates" : "normals")
                              : wrong + "; element skipped";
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
    for (; j < bad.size() && bad[j].line == line; ++j) {
      if (c.mergeDiags.size() >= kKeptPerCategory) {  // (all "obj-index": the chunk's cap)
        c.mergeFolded = bad.size() - j;
        return;
      }
      c.mergeDiags.push_back(badIndexDiag(textBegin, p, le, bad[j]));
    }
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
  for (const Chunk& c : chunks) out.onlyPlainTriangles &= c.countedOnlyPlainTriangles;
  // Each chunk's corners as they are (no copy: they are only summed over, in any order).
  for (Chunk& c : chunks) {
    if (out.onlyPlainTriangles && !c.countedCorners.empty())
      out.triangleCornerParts.push_back(std::move(c.countedCorners));
    freeList(c.countedCorners);
  }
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

}  // namespace

bool mergeChunks(std::vector<Chunk>& chunks, const char* textBegin, int threads, ObjData& obj,
                 std::vector<uint32_t>& lineBases) {
  const size_t nChunks = chunks.size();
  const char* tb = textBegin;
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
      return false;
    }
  }
  forChunks(nChunks, threads, [&](size_t i) { resolveChunk(chunks[i], bases[i], counts, tb); });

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
      std::vector<std::string> key = set;  // (order-free, as GroupTable's)
      std::sort(key.begin(), key.end());
      auto [it, ins] = groupIndex.try_emplace(std::move(key), int32_t(obj.groupSets.size()));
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
      raw.loc.line += bases[i].line;
      raw.state = resolveState(raw.state, r);
      raw.before[0] += uint32_t(bases[i].pos);
      raw.before[1] += uint32_t(bases[i].vt);
      raw.before[2] += uint32_t(bases[i].vn);
      raw.before[3] += uint32_t(bases[i].vp);
      obj.unrenderedStatements.push_back(std::move(raw));
    }
  }
  mergeCounted(obj, chunks, remaps, tot.pos);
  for (size_t i = 0; i < nChunks && !obj.firstFarVertex; ++i)
    if (const auto& far = chunks[i].farVertex) {
      obj.firstFarVertex = *far;
      obj.firstFarVertex->index += uint32_t(bases[i].pos);
      obj.firstFarVertex->loc.line += bases[i].line;
    }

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

  lineBases.resize(nChunks);
  for (size_t i = 0; i < nChunks; ++i) lineBases[i] = bases[i].line;
  return true;
}

}  // namespace illum::objparse
