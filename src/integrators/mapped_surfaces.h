// The surfaces of one shading bucket's hits with their material's texture maps applied, worked
// out for the whole bucket before it is shaded (tracePaths): the module then looks each map up
// for every hit in turn (applyMaterialMapsBatch), instead of every map of one hit after another.
// Per thread, in its PathBatch; the vectors keep their capacity, so no pass allocates.
#pragma once

#include <cstddef>
#include <vector>

#include "common/surface_interaction.h"
#include "integrators/material_textures.h"
#include "mtl/illum_table.h"
#include "scene/camera.h"

namespace illum {

struct MappedSurfaces {
  std::vector<SurfaceInteraction> surfaces;  // maps applied to ns
  std::vector<MaterialParams> params;        // the material with its maps applied
  std::vector<float> footprints;             // the ray cone's width at the hit
  std::vector<CameraRay> cameraRays;         // the differentials of first hits
  std::vector<MapHit> hits;
  std::vector<MaterialParams*> paramsOf;
  std::vector<Vec3f*> normalOf;

  void resize(size_t n) {
    surfaces.resize(n);
    params.resize(n);
    footprints.resize(n);
    cameraRays.resize(n);
    hits.resize(n);
    paramsOf.resize(n);
    normalOf.resize(n);
  }
};

}  // namespace illum
