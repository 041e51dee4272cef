#include "integrators/render_scene.h"

#include <algorithm>

#include "integrators/diffuse_kernel.h"

namespace illum {

void updateShadowModes(RenderScene& scene) {
  bool walk = false, anyMatte = false;
  for (const MaterialParams& m : scene.materials) {
    walk |= m.shadowTransparent() && !m.matte;
    anyMatte |= m.matte;
  }
  // Mattes outside the hidden triangles (made so by an edit) need the walk, as do hidden
  // triangles that are no longer mattes (they must block shadow rays again, and be met).
  // (Triangle by triangle: a matte material that no triangle uses needs nothing.)
  const bool anyHidden = !scene.hiddenTriangles.empty();
  bool visibleMatte = false, hiddenAllMattes = anyHidden;
  if ((anyMatte || anyHidden) && scene.mesh) {
    const TriangleMesh& mesh = *scene.mesh;
    for (size_t t = 0; t < mesh.triangleCount(); ++t) {
      const bool matte = scene.materials[mesh.materialIds[t]].matte;
      if (anyHidden && scene.hiddenTriangles[t])
        hiddenAllMattes &= matte;
      else
        visibleMatte |= matte;
    }
  }
  scene.mattesHidden = hiddenAllMattes;
  scene.rays.setOcclusionMask(hiddenAllMattes ? kRaySkipsHidden : kRaySeesEverything);
  scene.shadowsNeedTransmittance = walk || visibleMatte || (anyHidden && !hiddenAllMattes);
}

bool emissionVaries(const RenderScene& scene, uint32_t material) {
  const MaterialParams& m = scene.materials[material];
  if (!m.emissive() || m.matte) return false;
  if (m.halo && m.hasCoverage()) return true;
  if (!scene.textures) return false;
  const MaterialMaps& maps = scene.textures->maps(material);
  return maps.ke >= 0 || (maps.d >= 0 && (m.hasCoverage() || m.thinGlass));
}

std::unique_ptr<RenderScene> buildRenderScene(const TriangleMesh& mesh,
                                              std::vector<MaterialParams> materials,
                                              const Bounds3f& bounds,
                                              std::vector<LightDesc> sceneLights,
                                              Environment environment, const Camera& camera,
                                              const SceneTextures* textures) {
  auto scene = std::make_unique<RenderScene>();
  scene->mesh = &mesh;
  scene->materials = std::move(materials);
  scene->camera = camera;
  scene->textures = textures;
  // One pixel's footprint: constant for orthographic cameras, growing with distance for
  // perspective ones (the angle one pixel subtends).
  if (camera.orthographic)
    scene->cameraFootprint = 2 * camera.halfHeight / float(camera.height);
  else
    scene->cameraSpread = 2 * camera.tanHalfFovY / float(camera.height);

  LightSetInputs in;
  in.positions = &mesh.positions;
  in.indices = &mesh.indices;
  const size_t triangles = mesh.triangleCount();
  bool anyEmissive = false;
  bool anyMatte = false;
  for (const auto& m : scene->materials) {
    anyEmissive |= m.emissive();
    anyMatte |= m.matte;
  }
  if (anyEmissive) {
    in.triangleEmission.resize(triangles);
    for (size_t t = 0; t < triangles; ++t) {
      const MaterialParams& m = scene->materials[mesh.materialIds[t]];
      // Coverage d scales emission (obj-mtl-spec.md §4.1); a matte emits nothing.
      in.triangleEmission[t] = m.matte ? Vec3f(0.0f) : m.ke * m.d;
    }
  }
  in.sceneLights = std::move(sceneLights);
  in.environment = std::move(environment);
  in.sceneBounds = bounds;
  scene->lights = LightSet(std::move(in));

  if (triangles > 0) {
    if (anyMatte) {
      scene->hiddenTriangles.resize(triangles);
      for (size_t t = 0; t < triangles; ++t)
        scene->hiddenTriangles[t] = scene->materials[mesh.materialIds[t]].matte ? 1 : 0;
      // (A matte material no triangle uses hides nothing.)
      if (std::find(scene->hiddenTriangles.begin(), scene->hiddenTriangles.end(), 1) ==
          scene->hiddenTriangles.end())
        scene->hiddenTriangles.clear();
      scene->meshGeometry =
          scene->rays.addTriangles(mesh.positions, mesh.indices, scene->hiddenTriangles);
    } else {
      scene->meshGeometry = scene->rays.addTriangles(mesh.positions, mesh.indices);
    }
  }
  if (!scene->lights.quadIndices().empty())
    scene->quadLightGeometry =
        scene->rays.addTriangles(scene->lights.quadPositions(), scene->lights.quadIndices());
  if (!scene->lights.sphereCenters().empty())
    scene->sphereLightGeometry =
        scene->rays.addSpheres(scene->lights.sphereCenters(), scene->lights.sphereRadii());
  scene->rays.commit(true);
  updateShadowModes(*scene);
  chooseKernelMaterials(*scene);
  return scene;
}

}  // namespace illum
