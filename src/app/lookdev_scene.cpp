// [lookdev] scene files (issue #10): `illum render` on the lookdev stage.
#include <fmt/format.h>

#include "app/scene_setup.h"
#include "lookdev/material_library.h"

namespace illum {

void loadLookdevScene(PreparedScene& scene, const LoadOptions& options, Diagnostics& diagnostics) {
  const SceneDescription& d = scene.description;
  const LookdevDesc& l = d.lookdev;
  // Errors about the library or the material name the scene file's line that asked for them.
  MaterialLibrary library;
  try {
    library = loadMaterialLibrary(l.library, options, diagnostics);
  } catch (const LoadError& e) {
    throw LoadError(fmt::format("{}: {}", l.materialAt, e.what()));
  }
  const MtlMaterial* material = library.find(l.material);
  if (!material)
    throw LoadError(fmt::format("{}: {} has no material '{}' (it has: {})", l.materialAt,
                                printable(l.library.string()), excerpt(l.material),
                                library.names()));
  StageOptions s;
  s.geometry.shape = parseBallShape(l.ball).value_or(BallShape::ShaderBall);
  s.geometry.ground = l.ground;
  s.geometry.check = l.check;
  s.closeup = l.closeup;
  s.width = d.render.width;
  s.height = d.render.height;
  s.policy = parsePolicy(d.render.policy).value_or(kDefaultPolicy);
  if (d.environment.given) {
    if (d.environment.color)
      throw LoadError("[lookdev] takes an [environment] map (or none: the studio), not a colour");
    s.env = d.environment.map;
    s.envIntensity = d.environment.intensity;
    s.envRotation = d.environment.rotation;
  }
  try {
    scene.lookdev = std::make_unique<LookdevStage>(s);
  } catch (const StageError& e) {
    throw LoadError(e.what());
  }
  scene.lookdev->setMaterial(*material, diagnostics, false, library.path.string());
  scene.policy = s.policy;
  scene.model = scene.lookdev->model();
  scene.model.libraries = {library.library};
  scene.environmentSummary = scene.lookdev->environmentSummary();
  for (const MtlMaterial& m : scene.model.materials)
    scene.interpretations.push_back(interpretMtl(mtlInputsOf(m), s.policy));
  // What illum info reports of the stage: its camera and its environment (it has no other
  // lights, and planRender does not run for it).
  ScenePlan& plan = scene.plan;
  plan.camera = scene.lookdev->scene().camera;
  plan.cameraWhy = "the lookdev stage's camera, framing the ball";
  plan.framed = scene.model.bounds;
  plan.environment.kind = EnvironmentPlan::Kind::Map;
  plan.environment.summary = scene.environmentSummary;
  plan.census.environment = scene.environmentSummary;
}

}  // namespace illum
