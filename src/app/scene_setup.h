// From a scene description to something renderable: load the OBJ/MTL, interpret materials,
// choose the environment and camera, build the ray scene and lights.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "app/output_checks.h"
#include "core/diagnostics.h"
#include "integrators/material_textures.h"
#include "integrators/materials.h"
#include "integrators/render_scene.h"
#include "integrators/renderer.h"
#include "lookdev/lookdev_stage.h"
#include "mtl/illum_table.h"
#include "scene/camera.h"
#include "scene/model.h"
#include "scene/scene_description.h"

namespace illum {

// What lights a scene besides its emitters.
struct EnvironmentPlan {
  enum class Kind { None, Uniform, Map } kind = Kind::None;
  Vec3f radiance{0.0f};    // Uniform
  Environment map;         // Map: loaded (inactive when unreadable; the summary says so)
  bool isDefault = false;  // the white environment of a scene without emitters
  std::string summary;     // what info and the render summary print
};

// The render's lights as the render summary and `illum info` both count them: each emissive
// triangle is a light, and so is each [[light]] and the studio's key light.
struct LightCensus {
  size_t emissiveTriangles = 0;
  std::vector<std::string> sceneLights;  // the [[light]]s' types, in order
  bool studioKey = false;
  std::string environment;  // EnvironmentPlan::summary
  size_t count() const { return emissiveTriangles + sceneLights.size() + (studioKey ? 1 : 0); }
  // "3 lights (2 emissive triangles and 1 point light); environment: none (black)"
  std::string text() const;
};

const char* lightTypeName(LightType type);

// What a render of the scene uses, worked out before the BVH is built (planRender).
struct ScenePlan {
  bool studio = false;  // lit by the default studio (README, Bare OBJs)
  Camera camera;
  std::string cameraWhy;  // "from the scene file", or the auto camera's choices
  Bounds3f framed;        // what the camera frames
  EnvironmentPlan environment;
  std::vector<LightDesc> lights;  // the [[light]]s and the studio's key light
  LightCensus census;
  std::vector<MaterialParams> materials;  // shading parameters (moved into the render scene)
};

struct PreparedScene {
  SceneDescription description;
  Model model;
  std::vector<MaterialInterpretation> interpretations;  // index = Model::materials
  Policy policy = kDefaultPolicy;                       // from description.render.policy
  std::string environmentSummary;
  double loadSeconds = 0, buildSeconds = 0, textureSeconds = 0;
  std::unique_ptr<SceneTextures> textures;  // null until loadTextures()
  TriangleMesh displacedMesh;               // the mesh rendered when `disp` maps exist
  bool displaced = false;
  bool keepObjectIds = false;  // the objectid AOV reads TriangleMesh::objectIds
  AutoView autoView;           // the auto camera's choices (used when camera.from is absent)
  ScenePlan plan;              // planRender()
  bool studio = false;         // lit by the default studio (README, Bare OBJs)
  uint32_t groundMaterial = 0xffffffffu;     // the studio ground's material, if any
  std::unique_ptr<RenderScene> renderScene;  // null until buildRender()
  // A [lookdev] scene: the stage renders instead (its scene(), not renderScene); `model` is a
  // copy of its mesh and materials.
  std::unique_ptr<LookdevStage> lookdev;
  const TriangleMesh& renderMesh() const { return displaced ? displacedMesh : model.mesh; }
  const RenderScene& render() const { return lookdev ? lookdev->scene() : *renderScene; }
};

// The files a render of `scene` reads (the scene file, the OBJ or lookdev library, the MTL
// libraries, the texture maps, the environment map), for outputOverInput().
std::vector<NamedInput> sceneInputs(const PreparedScene& scene);
// The resolved texture maps of `materials`, as inputs ("a texture of material 'a'").
void addTextureInputs(const std::vector<MtlMaterial>& materials, std::vector<NamedInput>& inputs);

// The scene description of `scene` with the command line's --set overrides, or an exit code:
// the scene file alone is read first (its mistakes are load errors, exit 2), then with the
// overrides (theirs are usage errors, exit 1), so the user learns whose mistake it is. Messages
// go to stderr. Shared by render and info, which give the same code for the same mistake.
int describeScene(const std::string& scene, const std::vector<std::string>& sets,
                  SceneDescription& out);

struct RenderOptions;

// What `illum render` refuses in its long-render options before it loads the model (--aov or
// the scene's output.aovs, --tile, --samples, --adaptive-min-spp without --noise-threshold):
// kExitOk, or the exit code render gives and its message in `error`. `illum farm slurm` checks
// the options it gives every part with it; render takes the settings they give (`out`).
int checkRenderOptions(const RenderOptions& opt, const SceneDescription& d, std::string& error,
                       RenderSettings* out = nullptr);

struct OutputPlan;

// What `illum render` does between checking its options and rendering: loads the scene (the
// reads confined unless --allow-outside), refuses an empty one, builds it for rendering when
// `build`, refuses outputs that would replace an input, prints the warnings and applies
// --strict. Messages go to stderr as "WHO: error: ..."; returns the exit code (kExitOk: go on).
// `illum farm slurm` runs it once before submitting, without the build, so that what every
// part would refuse is refused there.
int loadSceneForRender(const RenderOptions& opt, const OutputPlan& outputs, bool build,
                       const char* who, PreparedScene& scene, Diagnostics& diagnostics);

// Loads the model and interprets its materials; warnings go to `diagnostics`. Throws LoadError
// when the OBJ itself cannot be read.
void loadPreparedScene(PreparedScene& scene, const LoadOptions& options, Diagnostics& diagnostics);

// Why the scene has nothing to render ("" when it has triangles): only points or lines, only
// free-form geometry, every face skipped (the warnings say why), or no geometry at all.
std::string emptySceneReason(const PreparedScene& scene, const Diagnostics& diagnostics);

// A [lookdev] scene (description.lookdev): reads the library (textures relative to it), builds
// the stage with the material on the ball under [environment]'s map or the studio. Throws
// LoadError when the library, the material or the map cannot be read.
void loadLookdevScene(PreparedScene& scene, const LoadOptions& options, Diagnostics& diagnostics);

// The renderer's settings from the scene description's [render] section.
RenderSettings renderSettings(const RenderDesc& render);

// Registers the texture maps (converting new images into the .tx cache) and applies `disp`.
void loadTextures(PreparedScene& scene, Diagnostics& diagnostics);

// The plan (scene.plan): the auto view, the studio decision (with `addGround`, its ground is
// added to the mesh), the textures, the shading materials, the environment, the lights and the
// camera. Warns when a default light is used. `illum info` plans without building.
void planRender(PreparedScene& scene, Diagnostics& diagnostics, bool addGround);

// What a render of the planned scene refuses (LoadError, exit 2): a vertex `disp` moved, the
// camera or a light beyond the supported range (scene/supported_range.h). `illum info` checks
// the same.
void checkSupportedRange(const PreparedScene& scene);

// The plan, then the environment map, the range checks and the BVH. Warns (never fails) on a
// missing environment map.
void buildRender(PreparedScene& scene, Diagnostics& diagnostics);

}  // namespace illum
