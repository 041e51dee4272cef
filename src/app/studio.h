// The default studio of a bare OBJ that has no emitters (README, Bare OBJs): a dim uniform sky,
// one soft key light above the camera's left shoulder and a neutral grey ground under the model,
// so that a white model under it shows its shape. Scene files keep their explicit lighting.
#pragma once

#include <vector>

#include "app/scene_setup.h"

namespace illum {

inline constexpr float kStudioSky = 0.3f;         // uniform environment radiance
inline constexpr float kStudioKeyIrradiance = 3;  // at the model's centre, facing the light
inline constexpr float kStudioGroundAlbedo = 0.35f;

// Whether `scene` gets the studio: no scene file, no [[light]], no [environment], no Ke.
bool wantsStudio(const PreparedScene& scene);

// Adds the grey ground (two triangles and their material) to the mesh under the model, along
// `scene.autoView.up`. Call before the textures are registered.
void addStudioGround(PreparedScene& scene);

// The key light: a square quad light facing the model, 45 degrees to the camera's left and 50
// degrees up, 5 model radii away, 2.5 radii wide.
LightDesc studioKeyLight(const PreparedScene& scene);

}  // namespace illum
