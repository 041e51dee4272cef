// Everything the integrators read while rendering, built once per render.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "accel/ray_scene.h"
#include "integrators/kernel_material.h"
#include "integrators/material_textures.h"
#include "lights/light_set.h"
#include "mtl/illum_table.h"
#include "scene/camera.h"
#include "scene/model.h"

namespace illum {

inline constexpr uint32_t kNoGeometry = 0xffffffffu;

struct RenderScene {
  const TriangleMesh* mesh = nullptr;
  std::vector<MaterialParams> materials;  // index = TriangleMesh::materialIds
  RayScene rays;
  uint32_t meshGeometry = kNoGeometry;
  uint32_t quadLightGeometry = kNoGeometry;
  uint32_t sphereLightGeometry = kNoGeometry;
  LightSet lights;
  Camera camera;
  // Shadow rays walk through surfaces (shadowTransmittance in path_tracer.h) instead of a plain
  // occlusion query, because some material lets them through partly: dissolve, thin glass, or
  // an illum 10 matte that is not hidden (below). See updateShadowModes().
  bool shadowsNeedTransmittance = false;
  // Per mesh triangle, 1 where it was an illum 10 shadow matte when the BVH was built: those
  // triangles are the mesh's hidden ones (RayScene::addTriangles with `hidden`). Empty: none.
  std::vector<uint8_t> hiddenTriangles;
  // Every hidden triangle is still a matte. A matte is seen only by the first hit of a camera
  // path (its light sample and coverage, obj-mtl-spec.md §2.3.5); every later ray passes it
  // straight through, and so do shadow rays. Such rays then skip the hidden triangles
  // (kRaySkipsHidden) instead of stopping at each matte to go on from it: a lookdev render's
  // bounces off the ball pass the ground this way, and its shadow rays keep plain packets.
  bool mattesHidden = false;
  const SceneTextures* textures = nullptr;  // null: no maps of any kind
  // Per material: its hits take the SIMD diffuse kernel (integrators/diffuse_kernel.h), and
  // the lobes the kernel shades them with.
  std::vector<uint8_t> diffuseKernel;
  // Per material: a kernel material whose maps change only its lobes (map_Kd, map_Ks, map_Ns,
  // decal). Its hits keep their own bucket, where the maps are looked up for all of them, and
  // those whose mapped material has the kernel's lobes (kernelLobes) take it with them
  // (tracePaths).
  std::vector<uint8_t> texturedKernel;
  std::vector<KernelMaterial> kernelMaterials;
  bool kernelGloss = false;  // some kernel material has the GGX lobe
  // Some light of a kernel scene is an area light (emissive triangles): MIS at a hit on it
  // reads the previous vertex, which the kernel then keeps.
  bool kernelAreaLights = false;
  // The scene's shadows are plain occlusion and its lights all of the kinds the lanes sample
  // (diffuse_shading.h's sampleLightLanes): the matte lanes (matte_kernel.h) may take its
  // illum 10 hits.
  bool laneLights = false;
  // The camera's ray cone: footprint width at the camera and growth per unit distance.
  float cameraFootprint = 0, cameraSpread = 0;
  // The classic policy: camera rays are shaded by the Whitted-style integrator (classic.h).
  bool classic = false;
  Vec3f ambient{0.0f};  // its Ia
};

// Recomputes shadowsNeedTransmittance, mattesHidden and the occlusion mask from the materials
// (after they change without a new BVH: lookdev's material edits).
void updateShadowModes(RenderScene& scene);

// Whether the emission of `material` varies over its surface: map_Ke, or coverage from map_d
// or -halo. The light list holds each emissive triangle's constant Ke d (its power, for the
// choice of light), so light samples on such an emitter take the emission a hit there sees
// (path_tracer.cpp), and the SIMD kernels, whose lights are constant, are not used.
bool emissionVaries(const RenderScene& scene, uint32_t material);

// Builds the BVH (high quality) and the light set from the shading materials (materials.h).
// `mesh` must outlive the RenderScene.
std::unique_ptr<RenderScene> buildRenderScene(const TriangleMesh& mesh,
                                              std::vector<MaterialParams> materials,
                                              const Bounds3f& bounds,
                                              std::vector<LightDesc> sceneLights,
                                              Environment environment, const Camera& camera,
                                              const SceneTextures* textures = nullptr);

}  // namespace illum
