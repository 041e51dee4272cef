// Bare OBJs as a new user meets them (README, Bare OBJs): the auto camera finds the up axis and
// a view that shows the model's shape, the default studio lights it, and faces wound against
// their normals follow the normals.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "scene/auto_view.h"
#include "test_scene.h"

namespace illum {
namespace {

using testing::renderSceneFilm;
using testing::TempDir;

// An axis-aligned box [lo, hi] with outward counter-clockwise faces.
std::string boxObj(Vec3f lo, Vec3f hi, int firstVertex = 1) {
  std::ostringstream o;
  for (int k = 0; k < 8; ++k)
    o << "v " << ((k & 1) ? hi.x : lo.x) << " " << ((k & 2) ? hi.y : lo.y) << " "
      << ((k & 4) ? hi.z : lo.z) << "\n";
  const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                       {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : f)
    o << "f " << q[0] + firstVertex << " " << q[1] + firstVertex << " " << q[2] + firstVertex << " "
      << q[3] + firstVertex << "\n";
  return o.str();
}

AutoView viewOf(const std::string& obj, const std::vector<std::string>& overrides = {}) {
  TempDir dir;
  const auto path = dir.write("m.obj", obj);
  PreparedScene scene;
  Diagnostics d;
  scene.description = loadSceneDescription(path, overrides);
  loadPreparedScene(scene, {}, d);
  return chooseAutoView(scene.model.mesh, scene.model.bounds, scene.description.camera);
}

TEST(AutoCamera, FindsTheUpAxis) {
  // A Z-up scene: a box standing on a ground square that faces +Z.
  const std::string zUp = "v -3 -3 0\nv 3 -3 0\nv 3 3 0\nv -3 3 0\nf 1 2 3 4\n" +
                          boxObj({-0.5f, -0.5f, 0}, {0.5f, 0.5f, 1}, 5);
  EXPECT_EQ(viewOf(zUp).up, Vec3f(0, 0, 1));
  // A closed tower three times as tall along Z as it is wide.
  EXPECT_EQ(viewOf(boxObj({0, 0, 0}, {1, 1, 3})).up, Vec3f(0, 0, 1));
  // A Y-up car-like box (long along Z, closed): the OBJ convention.
  EXPECT_EQ(viewOf(boxObj({0, 0, 0}, {1.8f, 1.4f, 4.5f})).up, Vec3f(0, 1, 0));
  // An open box (a room seen through its missing front): Y, seen from the front.
  const std::string room =
      "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\n"
      "v 1 1 1\nv -1 1 1\nf 1 2 3 4\nf 1 5 6 2\nf 4 3 7 8\nf 2 6 7 3\n"
      "f 1 4 8 5\n";
  const AutoView r = viewOf(room);
  EXPECT_EQ(r.up, Vec3f(0, 1, 0));
  EXPECT_EQ(r.toCamera, Vec3f(0, 0, 1)) << r.viewReason;
  // With a block inside, as in the corpus's CornellBox-Glossy and -Water: 14% more of the surface
  // faces the front than the back (the room alone: 20%). They were seen from three quarters,
  // from outside the side wall.
  const AutoView furnished = viewOf(room + boxObj({-0.6f, -1, -0.6f}, {0.6f, 0.2f, 0.6f}, 9));
  EXPECT_EQ(furnished.toCamera, Vec3f(0, 0, 1)) << furnished.viewReason;
  // Given: --up wins.
  EXPECT_EQ(viewOf(zUp, {"camera.up=\"y\""}).up, Vec3f(0, 1, 0));
  EXPECT_EQ(viewOf(zUp, {"camera.up=\"-x\""}).up, Vec3f(-1, 0, 0));
}

TEST(AutoCamera, ViewsAndTheFlatModelRule) {
  const std::string cube = boxObj({0, 0, 0}, {1, 1, 1});
  EXPECT_EQ(viewOf(cube, {"camera.view=\"front\""}).toCamera, Vec3f(0, 0, 1));
  EXPECT_EQ(viewOf(cube, {"camera.view=\"back\""}).toCamera, Vec3f(0, 0, -1));
  EXPECT_EQ(viewOf(cube, {"camera.view=\"right\""}).toCamera, Vec3f(1, 0, 0));
  EXPECT_EQ(viewOf(cube, {"camera.view=\"left\""}).toCamera, Vec3f(-1, 0, 0));
  const AutoView top = viewOf(cube, {"camera.view=\"top\""});
  EXPECT_EQ(top.toCamera, Vec3f(0, 1, 0));
  EXPECT_EQ(top.imageUp, Vec3f(0, 0, -1)) << "the front at the bottom of the image";
  // Z up: the front is -Y (as in Blender).
  EXPECT_EQ(viewOf(cube, {"camera.up=\"z\"", "camera.view=\"front\""}).toCamera, Vec3f(0, -1, 0));
  // Three-quarter: from the front's right and above.
  const AutoView q = viewOf(cube);
  EXPECT_GT(q.toCamera.x, 0.3f);
  EXPECT_GT(q.toCamera.y, 0.3f);
  EXPECT_GT(q.toCamera.z, 0.6f);
  // A flat ring in the YZ plane is never seen edge-on.
  std::ostringstream ring;
  const int n = 24;
  for (int i = 0; i < n; ++i) {
    const float a = 2 * kPi * float(i) / n;
    ring << "v 0 " << std::cos(a) << " " << std::sin(a) << "\nv 0 " << 0.6f * std::cos(a) << " "
         << 0.6f * std::sin(a) << "\n";
  }
  for (int i = 0; i < n; ++i) {
    const int a = 2 * i + 1, b = 2 * i + 2, c = 2 * ((i + 1) % n) + 2, d = 2 * ((i + 1) % n) + 1;
    ring << "f " << a << " " << d << " " << c << " " << b << "\n";
  }
  const AutoView r = viewOf(ring.str());
  EXPECT_GE(std::fabs(r.toCamera.x), 0.5f) << r.viewReason;
}

// Where world point p lands in the image (pixel coordinates, y down).
Vec2f project(const Camera& c, const Vec3f& p) {
  const Vec3f d = p - c.origin;
  const float z = dot(d, c.forward);
  const float sx = dot(d, c.right) / z / c.tanHalfFovY / c.aspect;
  const float sy = dot(d, c.up) / z / c.tanHalfFovY;
  return {(sx + 1) * 0.5f * float(c.width), (1 - sy) * 0.5f * float(c.height)};
}

// A unit cube as a bare OBJ: the auto camera shows three faces and the studio shades them
// differently; the grey ground around it is lit and carries a shadow.
TEST(AutoCamera, AUnitCubeShowsThreeDistinctlyShadedFaces) {
  TempDir dir;
  const auto path = dir.write("cube.obj", boxObj({0, 0, 0}, {1, 1, 1}));
  const auto out = renderSceneFilm(path, {"render.width=96", "render.height=72", "render.spp=64"},
                                   [](RenderSettings&) {});
  ASSERT_TRUE(out.scene.studio);
  const Camera& cam = out.scene.renderScene->camera;
  const ImageRGBA& img = out.image.rgba;
  auto mean = [&](const Vec3f& p) {
    const Vec2f px = project(cam, p);
    double sum = 0;
    int covered = 0;
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) {
        const float* v = img.at(int(px.x) + dx, int(px.y) + dy);
        sum += v[1];
        covered += v[3] >= 1.0f;
      }
    EXPECT_EQ(covered, 25) << "inside the cube's face";
    return sum / 25;
  };
  const double front = mean({0.5f, 0.5f, 1}), right = mean({1, 0.5f, 0.5f}),
               top = mean({0.5f, 1, 0.5f});
  for (auto [a, b] : {std::pair{front, right}, {front, top}, {right, top}})
    EXPECT_GT(std::fabs(a - b), 0.1 * std::max(a, b)) << front << " " << right << " " << top;
}

// A glass sphere with outward normals, its faces wound counter-clockwise (as the spec says)
// and clockwise (as some exporters write): both render as the same glass ball.
TEST(Winding, FacesFollowTheirNormals) {
  TempDir dir;
  dir.write("g.mtl", "newmtl glass\nKd 0 0 0\nKs 1 1 1\nNi 1.5\nillum 7\n");
  auto sphere = [](bool clockwise, bool normals) {
    std::ostringstream o;
    o << "mtllib g.mtl\nusemtl glass\n";
    const int seg = 24, rings = 12;
    for (int r = 0; r <= rings; ++r)
      for (int s = 0; s < seg; ++s) {
        const float th = kPi * float(r) / rings, ph = 2 * kPi * float(s) / seg;
        const Vec3f p(std::sin(th) * std::cos(ph), std::cos(th), -std::sin(th) * std::sin(ph));
        o << "v " << p.x << " " << p.y << " " << p.z << "\nvn " << p.x << " " << p.y << " " << p.z
          << "\n";
      }
    auto id = [&](int r, int s) { return r * seg + (s % seg) + 1; };
    for (int r = 0; r < rings; ++r)
      for (int s = 0; s < seg; ++s) {
        int q[4] = {id(r, s), id(r + 1, s), id(r + 1, s + 1), id(r, s + 1)};
        if (clockwise) std::swap(q[1], q[3]);
        o << "f";
        for (int k : q) o << " " << k << (normals ? "//" + std::to_string(k) : std::string());
        o << "\n";
      }
    return o.str();
  };
  auto render = [&](const std::string& obj) {
    dir.write("s.obj", obj);
    const auto toml = dir.write(
        "s.toml",
        "obj = \"s.obj\"\n[camera]\nfrom = [0, 0, 4]\nto = [0, 0, 0]\nfov = 35\n[render]\n"
        "width = 32\nheight = 32\nspp = 64\n[[light]]\ntype = \"quad\"\ncorner = [-3, -3, -4]\n"
        "edge1 = [6, 0, 0]\nedge2 = [0, 6, 0]\nintensity = 1\n");
    return renderSceneFilm(toml, {}, [](RenderSettings&) {}).image.rgba;
  };
  const ImageRGBA ccw = render(sphere(false, true)), cw = render(sphere(true, true));
  const ImageRGBA bubble = render(sphere(true, false));  // no normals: the winding decides
  auto difference = [](const ImageRGBA& a, const ImageRGBA& b) {
    double s = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i) s += std::fabs(a.pixels[i] - b.pixels[i]);
    return s / double(a.pixels.size());
  };
  const double same = difference(cw, ccw), inside = difference(bubble, ccw);
  EXPECT_GT(inside, 0.01) << "without normals a clockwise sphere is inside out (an air bubble)";
  EXPECT_LT(same, 0.05 * inside) << "with normals both windings are the same glass ball";
}

}  // namespace
}  // namespace illum
