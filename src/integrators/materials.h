// The one place a material's shading parameters are made, in two steps: its MTL record becomes
// the plain inputs of the illum table (mtlInputsOf, then interpretMtl in shaders/mtl), and the
// interpretation gains what the registered textures add (a `refl` map for escaping rays, map_d
// coverage). Per hit, materialAt() in path_tracer.cpp applies the material's maps to a copy.
#pragma once

#include <vector>

#include "integrators/material_textures.h"
#include "mtl/illum_table.h"
#include "scene/mtl_data.h"

namespace illum {

MtlInputs mtlInputsOf(const MtlMaterial& material);

// Index = material index; `textures` may be null (no maps of any kind).
std::vector<MaterialParams> shadingMaterials(
    const std::vector<MaterialInterpretation>& interpretations, const SceneTextures* textures);

}  // namespace illum
