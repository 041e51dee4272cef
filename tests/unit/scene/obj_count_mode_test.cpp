// Count mode (ObjParseOptions::storeFaces = false, used by `illum info`): plain faces are only
// counted, and countFaces() must report exactly what it reports for the fully stored parse --
// faces, triangles per material, faces without vt, bounds of the used positions -- with the
// same diagnostics, on one chunk and on many.
#include <gtest/gtest.h>

#include <map>
#include <sstream>

#include "core/hash.h"
#include "scene/auto_view.h"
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

// A file of many bad lines keeps each category's first kKeptPerCategory warnings and counts
// the rest, the same ones for any chunk count (each chunk keeps its own first ones; the merge
// passes on its count after them); bad face indices too.
TEST(ObjCountMode, ManyBadLinesKeepTheSameFirstWarningsForAnyChunkCount) {
  std::ostringstream s;
  s << "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  for (int i = 0; i < 3000; ++i) s << "vt x 0.5\nf 1 2 " << (i % 2 ? 3 : 99) << "\n";
  const std::string text = s.str();
  auto run = [&](int threads, size_t chunk) {
    setObjChunkSizeForTesting(chunk);
    Diagnostics d;
    ObjParseOptions options;
    options.threads = threads;
    parseObjText(text, "t.obj", d, options);
    setObjChunkSizeForTesting(size_t(1) << 20);
    return d;
  };
  const Diagnostics one = run(1, size_t(1) << 20), many = run(4, 512);
  const std::vector<Diagnostic> a = one.all(), b = many.all();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.size(), 2 * kKeptPerCategory);  // obj-syntax (the vt lines) and obj-index
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].line, b[i].line) << i;
    EXPECT_EQ(a[i].message, b[i].message) << i;
  }
  const std::map<std::string, size_t> folded = {{"obj-index", 1500 - kKeptPerCategory},
                                                {"obj-syntax", 3000 - kKeptPerCategory}};
  EXPECT_EQ(one.folded(), folded);
  EXPECT_EQ(many.folded(), folded);
  EXPECT_EQ(one.warningCount(), 4500u);
  EXPECT_EQ(many.warningCount(), 4500u);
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

// recordCountedTriangles (illum info's auto view without a mesh): a plain-triangle OBJ's counted
// corners are the full mesh's indices, in order, on one chunk and on many; a quad or a face
// with vn makes them unusable (the mesh would triangulate it or turn it over).
TEST(ObjCountMode, CountedTriangleCornersAreTheMeshIndices) {
  std::ostringstream s;
  for (int i = 0; i < 300; ++i) s << "v " << i % 17 << " " << (i * 7) % 13 << " " << i % 5 << "\n";
  s << "vt 0 0\nvt 1 0\nusemtl a\n";
  for (int t = 0; t < 2000; ++t) {
    const uint32_t a = hashValues(uint32_t(t), 1u) % 300 + 1,
                   b = hashValues(uint32_t(t), 2u) % 300 + 1,
                   c = hashValues(uint32_t(t), 3u) % 300 + 1;
    if (t % 3 == 0)
      s << "f " << a << "/1 " << b << "/2 " << c << "/1\n";
    else
      s << "f " << a << " " << b << " " << c << "\n";
  }
  const std::string text = s.str();
  for (size_t chunk : {size_t(1) << 20, size_t(256)}) {
    setObjChunkSizeForTesting(chunk);
    for (int threads : {1, 2}) {
      Diagnostics d;
      ObjParseOptions options;
      options.threads = threads;
      options.storeFaces = false;
      options.recordCountedTriangles = true;
      const ObjData counted = parseObjText(text, "t.obj", d, options);
      const TriangleMesh mesh = buildTriangleMesh(parse(text, true, threads).obj, {});
      EXPECT_TRUE(counted.faces.empty());
      EXPECT_TRUE(counted.counted.onlyPlainTriangles);
      std::vector<uint32_t> corners;
      for (const auto& part : counted.counted.triangleCornerParts)
        corners.insert(corners.end(), part.begin(), part.end());
      EXPECT_EQ(corners, mesh.indices) << chunk << " " << threads;
      for (const char* odd : {"f 1 2 3 4\n", "vn 0 0 1\nf 1//1 2//1 3//1\n"}) {
        const ObjData o = parseObjText(text + odd, "t.obj", d, options);
        EXPECT_FALSE(o.counted.onlyPlainTriangles) << odd;
        EXPECT_TRUE(o.counted.triangleCornerParts.empty()) << odd;
      }
    }
  }
  setObjChunkSizeForTesting(size_t(1) << 20);
}

// The auto view weighs the triangles' areas exactly: the same choice and the same reasons in any
// triangle order, from the mesh or from the counted corners.
TEST(ObjCountMode, TheAutoViewDoesNotDependOnTheTrianglesOrder) {
  std::ostringstream s;
  // A terrain-like sheet facing +Z with bumps, plus a few walls: the Z-up decision has reasons
  // with percentages in them.
  for (int y = 0; y <= 60; ++y)
    for (int x = 0; x <= 60; ++x)
      s << "v " << x << " " << y << " " << 0.3 * std::sin(x * 0.7) * std::cos(y * 0.4) << "\n";
  std::vector<std::string> faces;
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 60; ++x) {
      const int a = y * 61 + x + 1, b = a + 1, c = a + 62, d = a + 61;
      faces.push_back("f " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c));
      faces.push_back("f " + std::to_string(a) + " " + std::to_string(c) + " " + std::to_string(d));
    }
  std::string inOrder = s.str(), shuffled = s.str();
  for (const std::string& f : faces) inOrder += f + "\n";
  std::vector<size_t> order(faces.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [](size_t a, size_t b) {
    return hashValues(uint32_t(a), 5u) < hashValues(uint32_t(b), 5u);
  });
  for (size_t i : order) shuffled += faces[i] + "\n";
  Bounds3f bounds;
  const TriangleMesh mesh = buildTriangleMesh(parse(inOrder, true, 1).obj, {}, &bounds);
  const AutoView a = chooseAutoView(mesh, bounds, CameraDesc());
  Diagnostics d;
  ObjParseOptions options;
  options.storeFaces = false;
  options.recordCountedTriangles = true;
  const ObjData counted = parseObjText(shuffled, "t.obj", d, options);
  std::vector<TriangleList> parts;
  for (const auto& part : counted.counted.triangleCornerParts)
    parts.push_back(TriangleList{&counted.positions, &part});
  ASSERT_FALSE(parts.empty());
  const AutoView b = chooseAutoView(parts, bounds, CameraDesc());
  EXPECT_EQ(a.up, Vec3f(0, 0, 1));
  EXPECT_EQ(a.up, b.up);
  EXPECT_EQ(a.upReason, b.upReason);
  EXPECT_EQ(a.toCamera, b.toCamera);
  EXPECT_EQ(a.viewReason, b.viewReason);
}

}  // namespace
}  // namespace illum
