// Free-form surfaces (`surf`, obj-mtl-spec.md §1.5-1.7, §1.11) turned into triangles: the
// statements the OBJ parser kept are read in file order (cstype, deg, bmat, step, ctech, stech
// and the curv2 / surf bodies), each surface is evaluated on a grid that its stech chooses,
// trimmed by its trim and hole loops, and appended to the ObjData as ordinary faces with the
// surface's material, groups and smoothing state. Space curves (`curv`) are not rendered (§1.5).
#pragma once

#include <cstddef>

#include "core/diagnostics.h"
#include "scene/obj_data.h"

namespace illum {

struct FreeFormResult {
  size_t surfaces = 0;   // surfaces tessellated
  size_t dropped = 0;    // surfaces refused (each with a warning at its line)
  size_t triangles = 0;  // triangles appended
};

// Appends the tessellation of every valid `surf` of `obj` to its faces; warns at file:line for
// each element it cannot use and for what it reads but does not honour.
FreeFormResult tessellateSurfaces(ObjData& obj, Diagnostics& diagnostics);

// Tests: the triangles all of a file's surfaces may make (default kMaxFreeFormTriangles).
void setFreeFormTriangleBudgetForTesting(size_t triangles);
// Tests: the trimming work all of a file's surfaces may take (default kMaxTrimWork).
void setFreeFormTrimWorkForTesting(size_t work);

}  // namespace illum
