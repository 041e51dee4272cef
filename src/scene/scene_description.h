// The scene file (`*.toml`): which OBJ, camera, render settings, lights, environment, output.
// Schema documented in docs/scene-file.md. Every key can be overridden with `--set k=v`.
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "core/math.h"

namespace illum {

// Where a scene-file key was written, for messages about the file it names (empty: not from a
// scene file, or no line known).
struct KeyLocation {
  std::string file;
  int line = 0;
  // "scene.toml:LINE: " (or "scene.toml: "), "" when unknown: a message prefix.
  std::string prefix() const {
    if (file.empty()) return {};
    return line > 0 ? file + ":" + std::to_string(line) + ": " : file + ": ";
  }
};

struct CameraDesc {
  std::string type = "perspective";  // or "orthographic"
  std::optional<Vec3f> from, to;     // absent: frame the scene's bounds (scene/auto_view.h)
  Vec3f up{0.0f, 1.0f, 0.0f};
  bool upGiven = false;  // `up` was written (else the auto camera detects the up axis)
  // The auto camera's view when `from` is absent: three-quarter, front, back, left, right, top,
  // bottom (scene/auto_view.h).
  std::string view = "three-quarter";
  float fov = 40.0f;            // vertical, degrees (perspective)
  std::optional<float> height;  // visible height in scene units (orthographic)
};

struct RenderDesc {
  int width = 512;
  int height = 512;
  int spp = 64;
  int maxDepth = 16;  // path segments, camera ray included
  uint32_t seed = 0;
  int threads = 0;  // 0 = all cores; never changes the image
  // "sobol" (Owen-scrambled, stratified: the default) or "independent" (every sample its own
  // random point: noisier, but the variance AOV is then an unbiased estimate).
  std::string sampler = "sobol";
  std::string policy = "physical";  // material interpretation (shaders/mtl/policy.h)
  Vec3f ambient{0.0f};              // Ia of the classic policy's Ka Ia term
};

struct EnvironmentDesc {
  bool given = false;          // an [environment] table was present
  std::optional<Vec3f> color;  // uniform radiance
  std::filesystem::path map;   // lat-long, +Y up; resolved against the scene file
  KeyLocation mapAt;           // environment.map's line
  float intensity = 1.0f;
  float rotation = 0.0f;  // degrees about +Y
};

enum class LightType { Point, Spot, Directional, Sphere, Quad };

struct LightDesc {
  LightType type = LightType::Point;
  Vec3f color{1.0f};
  float intensity = 1.0f;  // point/spot: W/sr; directional: irradiance; sphere/quad: radiance
  Vec3f position{0.0f};    // point, spot, sphere (centre)
  Vec3f direction{0.0f, -1.0f, 0.0f};  // spot/directional: the direction the light travels
  float coneAngle = 30.0f;             // spot: half-angle of the full cone, degrees
  float coneFalloff = 5.0f;            // spot: width of the soft edge inside the cone, degrees
  float radius = 0.1f;                 // sphere
  Vec3f corner{0.0f}, edge1{1.0f, 0.0f, 0.0f}, edge2{0.0f, 0.0f, 1.0f};  // quad
  bool twoSided = false;                                                 // quad
  int index = 0;  // position in the [[light]] array, for messages
};

struct OutputDesc {
  std::filesystem::path file;     // resolved; empty = "<obj stem>.exr" in the current directory
  std::filesystem::path preview;  // optional
  std::vector<std::string> aovs;  // AOV names (film.h's aovName), checked by the render command
  KeyLocation aovsAt;             // output.aovs' line
};

// [lookdev] (issue #10): render a material of an MTL library on the lookdev stage (shader
// ball, ground, studio or [environment] map, fixed camera) instead of an OBJ.
struct LookdevDesc {
  bool given = false;
  std::filesystem::path library;  // resolved against the scene file
  std::string material;           // "lib.mtl:name" -> "name"
  std::string materialAt;         // "scene.toml:LINE" of that key, for messages about it
  std::string ball = "shaderball";
  bool ground = true, closeup = false, check = false;
};

struct SceneDescription {
  std::filesystem::path sceneFile;  // empty for a bare .obj
  std::filesystem::path objPath;
  KeyLocation objAt;  // the scene file's obj key
  CameraDesc camera;
  RenderDesc render;
  EnvironmentDesc environment;
  std::vector<LightDesc> lights;
  OutputDesc output;
  LookdevDesc lookdev;
};

struct SceneFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Usage errors in --set (malformed "key=value"): the app maps them to exit code 1.
struct OverrideError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Reads a scene file or a bare .obj (by extension), applies `overrides` ("a.b=value", value in
// TOML syntax, bare words taken as strings), validates every key and value. Throws
// SceneFileError with "file:line: message" for unreadable files, unknown keys, bad values.
SceneDescription loadSceneDescription(const std::filesystem::path& path,
                                      const std::vector<std::string>& overrides);

}  // namespace illum
