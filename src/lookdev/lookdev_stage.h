// The lookdev stage (issue #10): the shader ball, ground and reference objects
// (lookdev/shader_ball.h) under the studio or a given environment, framed by a fixed camera,
// with one material on the ball. Changing the ball's material or turning the environment
// keeps the BVH; the ball's textures are registered again only when its maps change.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "core/diagnostics.h"
#include "integrators/material_textures.h"
#include "integrators/render_scene.h"
#include "lights/environment.h"
#include "lookdev/shader_ball.h"
#include "mtl/illum_table.h"
#include "scene/model.h"

namespace illum {

struct StageOptions {
  StageGeometry geometry;
  bool closeup = false;       // frame the ball's top half
  std::filesystem::path env;  // lat-long EXR/HDR/...; empty: the studio
  float envRotation = 0;      // degrees about +Y
  float envIntensity = 1;
  int width = 512, height = 512;
  Policy policy = kDefaultPolicy;
  // Texture conversions for speed (TextureSetOptions::fastConversion): under --watch, where
  // each saved map is converted while the artist waits.
  bool fastTextureConversion = false;
};

// The stage's camera, as the stage renders (and illum info reports) it: from, to and the
// vertical field of view. The view is the ball's (its top half with closeup), as a square image
// shows it; a cell narrower than square keeps that view's width, and with check the field of
// view widens, if it must, until both reference spheres are inside the image with a margin,
// whatever the cell's aspect ratio (options.width x options.height).
CameraDesc stageCameraDesc(const StageOptions& options);

struct StageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class LookdevStage {
 public:
  // Builds the geometry, the environment and the BVH. Throws StageError when the environment
  // map cannot be read.
  explicit LookdevStage(const StageOptions& options);
  ~LookdevStage();

  // Puts `material` (its texture paths already resolved) on the ball. Its maps are registered
  // again only if they differ from the current ones or `reloadTextures`; a `disp` map rebuilds
  // the BVH (the displaced mesh). Warnings go to `diagnostics`, at `libraryFile`'s lines (the
  // MTL the material was read from).
  void setMaterial(const MtlMaterial& material, Diagnostics& diagnostics,
                   bool reloadTextures = false, const std::string& libraryFile = {});
  // Reads the --env map again (it changed on disk): "" or the error, the environment in use
  // then kept. Nothing to do for the studio.
  std::string reloadEnvironment();
  // Turns the environment to `degrees` (the light set only).
  void setEnvironmentRotation(float degrees);

  const RenderScene& scene() const { return *scene_; }
  const MaterialInterpretation& ballInterpretation() const {
    return interpretations_[kStageBallMaterial];
  }
  const MtlMaterial& ballMaterial() const { return model_.materials[kStageBallMaterial]; }
  const StageOptions& options() const { return options_; }
  const Model& model() const { return model_; }
  const CameraDesc& cameraDesc() const { return cameraDesc_; }  // stageCameraDesc(options())
  std::string environmentSummary() const;
  // Counters for --watch's log and tests: BVH builds and texture registrations so far.
  int bvhBuilds() const { return bvhBuilds_; }
  int textureLoads() const { return textureLoads_; }
  // The .tx files removed because an edit of their map file superseded them (removeSuperseded-
  // Conversions).
  int removedConversions() const { return removedConversions_; }

 private:
  void buildBvh();
  void refreshShading();
  void removeSupersededConversions();

  StageOptions options_;
  Model model_;             // the stage mesh and its five materials
  TriangleMesh displaced_;  // the mesh when the ball's material has `disp`
  bool displacedActive_ = false;
  Bounds3f ballBounds_, allBounds_;
  std::vector<MaterialInterpretation> interpretations_;
  std::unique_ptr<SceneTextures> textures_;
  std::string textureSignature_;
  Environment environment_;
  CameraDesc cameraDesc_;
  Camera camera_;
  std::unique_ptr<RenderScene> scene_;
  int bvhBuilds_ = 0, textureLoads_ = 0, removedConversions_ = 0;
  // The .tx this session converted, by map file and colour space.
  std::map<std::string, std::string> convertedHere_;
};

// The texture maps of a material and all their options, as one string: equal strings, same
// registrations.
std::string textureSignature(const MtlMaterial& material);

}  // namespace illum
