// The classic policy's renderer (DESIGN.md §4, obj-mtl-spec.md §2.3.2): the 1995 Wavefront
// equations evaluated as written, Whitted style (Whitted 1980). Per camera ray, at the first
// surface:
//
//   colour = Ka Ia + Kd D + Ks S + Ks Ir + ...            (the model's row of §2.3.2)
//   D = sum_j (N.L_j) I_j,  S = sum_j (N.H_j)^Ns I_j,  S_F = sum_j (N.H_j)^Ns Fr(L_j.H_j) I_j
//
// with one term per light (the environment is background only, never a light), Ia the scene
// file's [render] ambient, Fr Schlick with F0 = Ks (models 5 and 7 only), reflection and
// refraction rays traced recursively where the model says "ray trace on" (Ir and It), Tf on
// every refraction, d as a blend with what lies behind (and model 4's dissolve boost). Area
// lights contribute one sampled point per camera sample, so a render converges to their
// integral; point, spot and directional lights are exact. It is not energy conserving.
#pragma once

#include "integrators/path_batch.h"
#include "integrators/render_scene.h"

namespace illum {

// Shades every path of the batch from its camera ray; radiance and alpha are left in it.
void traceClassic(const RenderScene& scene, PathBatch& batch, int maxDepth,
                  TextureThread* texThread);

}  // namespace illum
