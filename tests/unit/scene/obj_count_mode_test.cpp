// Count mode (ObjParseOptions::storeFaces = false, used by `illum info`): plain faces are only
// counted, and countFaces() must report exactly what it reports for the fully stored parse --
// faces, triangles per material, faces without vt, bounds of the used positions -- with the
// same diagnostics, on one chunk and on many.
#include <gtest/gtest.h>

#include <sstream>

#include "scene/mesh_builder.h"
#include "scene/obj_parser.h"

namespace illum {
namespace {

struct Parsed {
  ObjData obj;
  std::vector<std::string> diagnostics;
};

Parsed parse(const std::string& text, bool store, int threads) {
  Diagnostics d;
  ObjParseOptions options;
  options.threads = threads;
  options.storeFaces = store;
  Parsed p{parseObjText(text, "t.obj", d, options), {}};
  for (const auto& x : d.all()) p.diagnostics.push_back(Diagnostics::format(x));
  return p;
}

void expectSameCounts(const std::string& text, bool expectCounted) {
  MeshBuildOptions build;
  build.materialMap = {2, 1, 3};  // usemtl names in first-use order -> model materials
  for (int threads : {1, 2}) {
    Parsed stored = parse(text, true, threads), counted = parse(text, false, threads);
    EXPECT_EQ(stored.obj.counted.faces, 0u);
    EXPECT_EQ(counted.obj.counted.faces > 0, expectCounted);
    EXPECT_EQ(stored.diagnostics, counted.diagnostics);
    EXPECT_EQ(stored.obj.positions.size(), counted.obj.positions.size());
    Bounds3f b0, b1, meshBounds;
    FaceTotals t0 = countFaces(stored.obj, build, 4, &b0);
    FaceTotals t1 = countFaces(counted.obj, build, 4, &b1);
    TriangleMesh mesh = buildTriangleMesh(stored.obj, build, &meshBounds);
    EXPECT_EQ(t0.faces, stored.obj.faces.size());
    EXPECT_EQ(t0.triangles, mesh.triangleCount());
    EXPECT_EQ(t1.faces, t0.faces);
    EXPECT_EQ(t1.triangles, t0.triangles);
    EXPECT_EQ(t1.trianglesPerMaterial, t0.trianglesPerMaterial);
    EXPECT_EQ(t1.untexturedTrianglesPerMaterial, t0.untexturedTrianglesPerMaterial);
    std::vector<size_t> perMaterial(4, 0);
    for (uint32_t m : mesh.materialIds) ++perMaterial[m];
    EXPECT_EQ(t0.trianglesPerMaterial, perMaterial);
    EXPECT_EQ(b0.lo, meshBounds.lo);
    EXPECT_EQ(b0.hi, meshBounds.hi);
    EXPECT_EQ(b1.lo, b0.lo);
    EXPECT_EQ(b1.hi, b0.hi);
  }
}

// Materials switching across chunk boundaries, quads and triangles, faces with and without vt,
// faces the fast path declines (relative indices, comments), and a vertex no face uses (it must
// stay out of the bounds).
std::string mixedText(int blocks) {
  std::ostringstream s;
  s << "v 100 100 100\nvt 0 0\nvt 1 1\n";
  for (int b = 0; b < blocks; ++b) {
    const int base = 1 + 4 * b + 1;
    s << "v " << b << " 0 0\nv " << b << " 1 0\nv " << b << " 1 " << -b << "\nv 0 0 " << b << "\n";
    if (b % 7 == 3) s << "usemtl m" << (b % 3) << "\n";
    s << "f " << base << " " << base + 1 << " " << base + 2 << "\n";
    s << "f " << base << "/1 " << base + 1 << "/2 " << base + 2 << "/1 " << base + 3 << "/2\n";
    if (b % 5 == 0) s << "f -4 -3 -1 # relative\n";
  }
  return s.str();
}

TEST(ObjCountMode, CountsMatchTheStoredParse) {
  expectSameCounts(mixedText(40), true);
  setObjChunkSizeForTesting(256);  // many chunks, material state inherited across them
  expectSameCounts(mixedText(400), true);
  setObjChunkSizeForTesting(size_t(1) << 20);
}

TEST(ObjCountMode, OutOfRangeIndexFallsBackToStoringAndDropsTheFace) {
  const std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\nf 2 3 1 4\n";
  Parsed counted = parse(text, false, 1);
  EXPECT_EQ(counted.obj.counted.faces, 0u);  // stored instead, so the bad faces are dropped
  EXPECT_EQ(counted.obj.faces.size(), 1u);
  EXPECT_EQ(counted.diagnostics.size(), 2u);
  expectSameCounts(text, false);
}

TEST(ObjCountMode, NoFacesAndOnlyDeclinedFaces) {
  expectSameCounts("v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\n", false);
  expectSameCounts("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 # comment\nf -3 -2 -1\n", false);
}

}  // namespace
}  // namespace illum
