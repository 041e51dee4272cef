// Lossless record of what an OBJ file said (obj-mtl-spec.md §1). Nothing here is triangulated or
// interpreted; src/scene/mesh_builder turns it into render geometry.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/math.h"

namespace illum {

// Where a statement came from. `file` indexes ObjData::files (the OBJ itself is 0).
struct SourceLoc {
  uint32_t file = 0;
  uint32_t line = 0;  // 1-based physical line where the statement starts
};

// One corner of a face/line: 0-based indices into ObjData lists, -1 when absent.
struct Corner {
  int32_t v = -1;
  int32_t vt = -1;
  int32_t vn = -1;
};

// Per-element state captured from the state-setting statements (§1.9, §1.10).
struct ElementState {
  int32_t material = -1;       // index into ObjData::materialNames; -1 = no usemtl yet (white)
  int32_t smoothingGroup = 0;  // 0 = off
  int32_t groupSet = 0;        // index into ObjData::groupSets (set 0 = {"default"})
  int32_t object = -1;         // index into ObjData::objectNames; -1 = none
  int32_t mergingGroup = 0;    // mg, 0 = off
  int32_t lod = 0;
};

struct Face {
  uint32_t firstCorner = 0;   // into ObjData::corners
  uint32_t cornerCount = 0;   // >= 3 for every face that was kept
  bool hasTexcoords = false;  // every corner has vt
  bool hasNormals = false;    // every corner has vn
  ElementState state;
  SourceLoc loc;
};

struct Polyline {            // `l`
  uint32_t firstCorner = 0;  // into ObjData::corners (vn always -1)
  uint32_t cornerCount = 0;
  ElementState state;
  SourceLoc loc;
};

struct PointSet {           // `p`: each index is its own point element
  uint32_t firstIndex = 0;  // into ObjData::pointIndices
  uint32_t count = 0;
  ElementState state;
  SourceLoc loc;
};

// Statements kept verbatim (free-form geometry, display attributes, anything not rendered yet):
// keyword plus its arguments after line continuation, with the place it was read.
struct RawStatement {
  std::string keyword;
  std::vector<std::string> args;
  SourceLoc loc;
  // OBJ statements only: the element state where it was written, and how many v, vt, vn and vp
  // came before it (relative indices of `surf`, `curv`, `curv2` and `sp` count back from there).
  ElementState state;
  uint32_t before[4] = {0, 0, 0, 0};
};

struct ObjData {
  std::vector<std::string> files;  // files[0] = the OBJ path as given; later entries: call'ed files
                                   // (each once, in first-call order, path as opened)

  // Vertex data, numbered from 0 here (file numbering minus 1), in file order.
  std::vector<Vec3f> positions;
  std::vector<float> weights;           // `w` of `v x y z w`, one per position (default 1)
  std::vector<Vec3f> vertexColors;      // `v x y z r g b`: one per position when any vertex had one
  std::vector<uint8_t> hasVertexColor;  // 1 per position, whether that `v` gave a colour
  std::vector<Vec3f> texcoords;         // vt u [v [w]], missing components 0
  std::vector<Vec3f> normals;           // vn as written (not normalised)
  std::vector<Vec3f> paramVertices;     // vp u [v [w]]

  std::vector<Corner> corners;
  std::vector<Face> faces;
  std::vector<Polyline> lines;
  std::vector<int32_t> pointIndices;
  std::vector<PointSet> points;

  std::vector<std::string> materialNames;           // distinct usemtl names, first-use order
  std::vector<SourceLoc> materialNameLocs;          // first `usemtl` of each name (added)
  std::vector<std::vector<std::string>> groupSets;  // distinct `g` name sets; [0] = {"default"}
  std::vector<std::string> objectNames;             // distinct `o` names

  // mtllib entries in order of appearance, as written (after quote/escape handling), with loc.
  struct LibraryRef {
    std::string name;
    SourceLoc loc;
    // Added for §4.10: entries of one `mtllib` statement share `statement` (0-based count of
    // mtllib statements) and `wholeRemainder` (the statement's arguments as written, trimmed),
    // so the loader can first test whether the whole remainder names one existing file.
    uint32_t statement = 0;
    std::string wholeRemainder;
  };
  std::vector<LibraryRef> materialLibraries;

  // Faces that were read but not stored in `faces`/`corners` (ObjParseOptions::storeFaces =
  // false; all zero/empty otherwise): plain `f` statements with absolute indices, every one of
  // them valid (when any index is out of range the parser stores all faces instead).
  struct CountedFaces {
    uint64_t faces = 0;
    // Index = material + 1 (0: faces before any usemtl); size = materialNames.size() + 1 when
    // any face was counted. Triangles are cornerCount - 2 per face.
    std::vector<uint64_t> triangles;
    std::vector<uint64_t> trianglesWithoutTexcoords;  // same index: faces without vt
    std::vector<uint64_t> positionsUsed;  // bit i (word i / 64): position i is a corner of one
    // ObjParseOptions::recordCountedTriangles: when onlyPlainTriangles, the counted faces'
    // position indices, three per triangle as a mesh would hold them, one part per parse chunk
    // in file order (empty otherwise).
    std::vector<std::vector<uint32_t>> triangleCornerParts;
    bool onlyPlainTriangles = true;
  };
  CountedFaces counted;

  // The first `v` with a coordinate beyond the range illum renders (scene/supported_range.h),
  // where it was written: loadModel refuses the model and names that line.
  struct FarVertex {
    uint32_t index = 0;  // into positions
    Vec3f position{0.0f};
    SourceLoc loc;
    uint32_t column = 0;  // of the statement
  };
  std::optional<FarVertex> firstFarVertex;

  // Free-form geometry (cstype, deg, bmat, step, curv, curv2, surf, parm, trim, hole, scrv, sp,
  // end, con), display/render attributes (bevel, c_interp, d_interp, lod, shadow_obj, trace_obj,
  // ctech, stech, maplib, usemap), `call`, `csh` (never executed) and superseded 2.11 statements.
  // `call` is executed (the called file's statements follow it, §1.3); its record stays here.
  std::vector<RawStatement> unrenderedStatements;
};

}  // namespace illum
