// Helpers for tests that render: write small OBJ/MTL/TOML files into a fresh temporary
// directory and render them in-process through the same pipeline as `illum render`.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "app/scene_setup.h"
#include "integrators/renderer.h"
#include "temp_dir.h"

namespace illum::testing {

// A UV sphere as OBJ text (positions, faces; smoothing group 1 unless faceted).
inline std::string uvSphereObj(float radius, int segments, int rings, bool faceted,
                               const std::string& material, Vec3f center = Vec3f(0.0f)) {
  std::ostringstream o;
  o.precision(9);
  o << "usemtl " << material << "\n" << (faceted ? "s off\n" : "s 1\n");
  auto vertex = [&](float x, float y, float z) {
    o << "v " << center.x + x << " " << center.y + y << " " << center.z + z << "\n";
  };
  vertex(0, radius, 0);
  for (int r = 1; r < rings; ++r) {
    float theta = kPi * float(r) / float(rings);
    for (int s = 0; s < segments; ++s) {
      float phi = 2 * kPi * float(s) / float(segments);
      vertex(radius * std::sin(theta) * std::cos(phi), radius * std::cos(theta),
             -radius * std::sin(theta) * std::sin(phi));
    }
  }
  vertex(0, -radius, 0);
  auto ring = [&](int r, int s) { return 2 + (r - 1) * segments + (s % segments); };
  const int bottom = 2 + (rings - 1) * segments;
  for (int s = 0; s < segments; ++s) o << "f 1 " << ring(1, s) << " " << ring(1, s + 1) << "\n";
  for (int r = 1; r < rings - 1; ++r)
    for (int s = 0; s < segments; ++s)
      o << "f " << ring(r, s) << " " << ring(r + 1, s) << " " << ring(r + 1, s + 1) << " "
        << ring(r, s + 1) << "\n";
  for (int s = 0; s < segments; ++s)
    o << "f " << ring(rings - 1, s) << " " << bottom << " " << ring(rings - 1, s + 1) << "\n";
  return o.str();
}

struct RenderOutput {
  ImageRGBA image;
  Diagnostics diagnostics;
  RenderStats stats;
};

// Renders a scene file or OBJ with optional `--set` overrides; `tweak` may change settings
// that have no scene-file key (the batch size).
inline RenderOutput renderScene(const std::filesystem::path& scene,
                                const std::vector<std::string>& overrides = {},
                                const std::function<void(RenderSettings&)>& tweak = {}) {
  RenderOutput out;
  PreparedScene prepared;
  prepared.description = loadSceneDescription(scene, overrides);
  loadPreparedScene(prepared, {}, out.diagnostics);
  buildRender(prepared, out.diagnostics);
  RenderSettings settings = renderSettings(prepared.description.render);
  if (tweak) tweak(settings);
  out.image = renderImage(*prepared.renderScene, settings, nullptr, &out.stats);
  return out;
}

struct FilmOutput {
  Film film;
  FilmImage image;  // resolved with the settings' AOVs
  PreparedScene scene;
};

// Renders like renderScene, keeping the film and its AOVs (`tweak` sets aovMask, region, ...).
inline FilmOutput renderSceneFilm(const std::filesystem::path& scene,
                                  const std::vector<std::string>& overrides,
                                  const std::function<void(RenderSettings&)>& tweak) {
  FilmOutput out;
  Diagnostics diagnostics;
  out.scene.description = loadSceneDescription(scene, overrides);
  RenderSettings settings = renderSettings(out.scene.description.render);
  if (tweak) tweak(settings);
  out.scene.keepObjectIds = settings.aovMask & aovBit(Aov::ObjectId);
  loadPreparedScene(out.scene, {}, diagnostics);
  buildRender(out.scene, diagnostics);
  out.film = renderFilm(*out.scene.renderScene, settings, nullptr, nullptr);
  out.image = out.film.resolve(settings.aovMask);
  return out;
}

// The plane named `name` of a resolved film (fails the test when absent).
inline const std::vector<float>& planeOf(const FilmImage& image, const std::string& name) {
  for (const auto& p : image.planes)
    if (p.name == name) return p.values;
  ADD_FAILURE() << "no plane " << name;
  static const std::vector<float> none;
  return none;
}

// Mean of channel c over the pixels whose alpha is 1 and that lie inside the central
// `fraction` of the image (in each axis).
inline double meanChannel(const ImageRGBA& img, int c, float fraction = 1.0f) {
  double sum = 0;
  size_t n = 0;
  const int x0 = int(img.width * (1 - fraction) / 2), x1 = img.width - x0;
  const int y0 = int(img.height * (1 - fraction) / 2), y1 = img.height - y0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const float* p = img.at(x, y);
      if (p[3] < 1) continue;
      sum += p[c];
      ++n;
    }
  return n ? sum / double(n) : 0.0;
}

}  // namespace illum::testing
