#include "integrators/render_scene.h"

#include "integrators/diffuse_kernel.h"

namespace illum {

void updateShadowModes(RenderScene& scene) {
  bool walk = false, anyMatte = false;
  for (const MaterialParams& m : scene.materials) {
    walk |= m.shadowTransparent() && !m.matte;
    anyMatte |= m.matte;
  }
  if (scene.mattesSkippedInOcclusion) {
    const TriangleMesh& mesh = *scene.mesh;
    for (size_t t = 0; t < scene.matteTriangles.size(); ++t)
      scene.matteTriangles[t] = scene.materials[mesh.materialIds[t]].matte ? 1 : 0;
  }
  scene.shadowsNeedTransmittance = walk || (anyMatte && !scene.mattesSkippedInOcclusion);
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
    scene->meshGeometry = scene->rays.addTriangles(mesh.positions, mesh.indices);
    if (anyMatte) {
      scene->matteTriangles.assign(triangles, 0);
      scene->rays.skipInOcclusion(scene->meshGeometry, scene->matteTriangles.data());
      scene->mattesSkippedInOcclusion = true;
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
