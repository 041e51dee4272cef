// A free-form surface as triangles (obj-mtl-spec.md §1.11.10): the surface evaluated in
// homogeneous form with its partial derivatives (§1.11.1), sampled on a parameter grid that its
// `stech` chooses per segment, trimmed by its `trim` / `hole` loops (the 2D curves polygonised
// with the surface's `ctech`), with texture coordinates and normals as §1.11.6 gives them.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/math.h"
#include "scene/freeform_basis.h"

namespace illum::freeform {

// An approximation technique, `ctech` (curves) or `stech` (surfaces), §1.10.
struct Technique {
  enum Kind { None, CParm, CParmA, CParmB, CSpace, Curv } kind = None;
  double a = 0, b = 0;
};

// A `curv2`: a curve in a surface's parameter space; points are the vp (u, v, weight).
struct Curve2D {
  Basis basis;
  bool rational = false;
  std::vector<Vec3f> points;
};

// One trimming loop: pieces of 2D curves from u0 to u1, joined end to end (§1.7).
struct TrimLoop {
  struct Piece {
    const Curve2D* curve = nullptr;
    double u0 = 0, u1 = 0;
  };
  bool hole = false;
  std::vector<Piece> pieces;
};

struct SurfaceSpec {
  Basis basis[2];  // u, v
  bool rational = false;
  // The control points, u index fastest (§1.11.7): x, y, z and weight; texture vertices and
  // normals of every point, or none.
  std::vector<std::array<double, 4>> points;
  std::vector<Vec3f> texcoords, normals;
  double range[2][2] = {{0, 1}, {0, 1}};  // [s0, s1], [t0, t1]
  Technique stech, ctech;
  std::vector<TrimLoop> loops;       // in body order: a trim starts a region, holes follow it
  std::vector<Vec3f> specialPoints;  // sp: (u, v) parameter vertices
  bool smooth = true;                // smoothing group on: normals per vertex
  // When above 0, every segment of both directions is cut into this many pieces, whatever the
  // technique (the reader's: surfaces that share edges then sample them alike).
  int uniformPieces = 0;
  // When above 0, at most this many grid points (the reader's share of the file's budget,
  // kMaxFreeFormTriangles; below the per-surface cap it coarsens the grid the same way).
  size_t maxGridPoints = 0;
  // When above 0, at most this much trimming work (edge entries indexed and tested by rows;
  // the reader's share of kMaxTrimWork): beyond it the surface fails.
  size_t maxTrimWork = 0;
};

// All the free-form surfaces of a file together make at most about this many triangles (as a
// displacement's cap): a few lines of `stech cparma 100 100` no longer make gigabytes.
inline constexpr size_t kMaxFreeFormTriangles = size_t(1) << 23;
// And their trimming at most this much work (about a second): a file of surfaces trimmed by
// loops that zigzag over them no longer takes hours.
inline constexpr size_t kMaxTrimWork = size_t(1) << 28;

struct Tessellation {
  std::vector<Vec3f> positions;
  std::vector<Vec3f> normals;    // per position, when spec.smooth
  std::vector<Vec3f> texcoords;  // per position
  std::vector<uint32_t> triangles;
  std::vector<uint32_t> border;    // the vertices on the parameter rectangle's edges
  std::vector<std::string> notes;  // what was capped or approximated, for a warning each
  std::string failed;              // why the surface cannot be tessellated ("" when it was)
  size_t trimWork = 0;             // the trimming's work (SurfaceSpec::maxTrimWork)
};

Tessellation tessellate(const SurfaceSpec& spec);
// The most pieces the surface's technique gives any of its segments (without trimming).
int finestPieces(const SurfaceSpec& spec);

}  // namespace illum::freeform
