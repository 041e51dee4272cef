// The SIMD shading kernel for the commonest hits: an opaque, untextured Lambert material (illum
// 1, or 2/3/8 without Ks), or Lambert + GGX reflection (illum 2 and 3 with Ks, not a mirror, ray
// trace on, no refl map), also with map_Kd, map_Ks, map_Ns and decal (their lobes per hit), in
// a scene whose lights are emissive triangles, point and directional
// lights and the environment (uniform or a map). Eight paths at a time run the same steps as the
// general shading code (emission with MIS, next-event estimation with MIS, BSDF sampling by lobe,
// Russian roulette), on SIMD lanes: the sampler's dimension groups, light selection, light
// sampling and the lobes are evaluated lane-parallel (src/core/simd.h). The shading
// itself is in diffuse_shading.h; this driver gathers eight paths' hits and state into lanes
// (with AVX2 gathers where the CPU has them) and scatters the results back.
//
// The same estimator with the same sample dimensions, not the same bits: its sincos is our
// polynomial where the general path calls libm, and it takes the Lambert weight f cos / pdf as
// Kd exactly. Rendered with and without it, images agree to rounding (tests/statistical/
// determinism_test.cpp). Its AVX2 and baseline builds give the same bits.
//
// Which hits take the kernel is fixed by the material and the scene (and for a textured
// material by the hit's mapped values), never by the batch, so images do not depend on batch
// size or thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "integrators/path_batch.h"
#include "integrators/render_scene.h"

namespace illum {

// Sets scene.diffuseKernel, per material whether its hits may take the kernel in this scene
// (empty when the scene's lights rule the kernel out), and scene.kernelMaterials, the lobes the
// kernel shades them with; and scene.laneLights.
void chooseKernelMaterials(RenderScene& scene);

// The kernel's lobes for material p, if it has exactly the kernel's: Lambert alone (Kd in
// (0, 1]), or Lambert and GGX reflection as illum 2 and 3 build them (no Fresnel factor, seen by
// traced rays and the environment alike, not a mirror). Their weights and selection
// probabilities do not depend on the angle, so the Bsdf built at normal incidence gives them
// for every hit. Also what a textured kernel material's hit takes, its maps applied.
bool kernelLobes(const MaterialParams& p, KernelMaterial& out);

// Shades paths ids[0, n) (all hits on mesh triangles of kernel materials). Paths that go on
// are appended to `live`; queued shadow rays to b.shadowIds. clampIndirect: --clamp-indirect's
// limit (0: off), applied as path_tracer.cpp's clampIndirect(). `lobes`, if given, are each
// hit's (ids' order) for a textured kernel material (RenderScene::texturedKernel), in place of
// the material's.
void shadeDiffuse(const RenderScene& scene, PathBatch& b, const uint32_t* ids, int n, int maxDepth,
                  float clampIndirect, std::vector<uint32_t>& live,
                  const KernelMaterial* lobes = nullptr);

}  // namespace illum
