// Environment::sample for eight lanes at once, for the SIMD kernels: the map's searches (the
// marginal's guided binary search, then the row's) run lane-parallel on gathered table
// entries, each lane doing sample()'s comparisons and arithmetic in sample()'s order, so a
// lane's direction, radiance and pdf are sample()'s bits (tests/unit/lights/environment_test.cpp).
// One scalar sample costs about 200 instructions of mispredicted search branches; eight lanes here
// share them.
//
// Every function is forced inline (core/simd.h): each kernel's ISA clones get their own copies.
#pragma once

#include "core/simd.h"
#include "lights/environment.h"

namespace illum::simd {

// base[index] per lane. Lane by lane: AVX2's gathers are no faster on Zen 3, and a scalar
// loop needs no ISA-specific clone.
ILLUM_SIMD_INLINE vf gatherFloats(const float* base, vi index) {
  vf r;
  for (int k = 0; k < kWidth; ++k) r[k] = base[index[k]];
  return r;
}
ILLUM_SIMD_INLINE vi gatherInts(const uint32_t* base, vi index) {
  vi r;
  for (int k = 0; k < kWidth; ++k) r[k] = int32_t(base[index[k]]);
  return r;
}

ILLUM_SIMD_INLINE vf toFloat(vi a) { return __builtin_convertvector(a, vf); }
// Truncation towards zero, as a cast of a non-negative float to an integer.
ILLUM_SIMD_INLINE vi toInt(vf a) { return __builtin_convertvector(a, vi); }
ILLUM_SIMD_INLINE vi minInt(vi a, vi b) { return a < b ? a : b; }

// The first index in [first, first + len) whose value(index) exceeds u, or first + len
// (Distribution2D::upperBound's steps, std::upper_bound's comparisons), lane-parallel.
template <typename Value>
ILLUM_SIMD_INLINE vi upperBoundLanes(vi first, vi len, vf u, Value value) {
  while (anyTrue(len > 0)) {
    const vi searching = len > 0;
    const vi half = len >> 1;  // len >= 0
    const vf mid = value(simd::select(searching, first + half, splati(0)));
    const vi right = searching & ~(u < mid);
    first = simd::select(right, first + half + 1, first);
    len = simd::select(searching, simd::select(right, len - half - 1, half), len);
  }
  return first;
}

// Distribution1D::sampleContinuous (with its guide table), lane-parallel: v, the density and
// the bin.
ILLUM_SIMD_INLINE vf sampleMarginalLanes(const Distribution1D& d, vf u, vf* pdf, vi* bin) {
  const float* cdf = d.cdf().data();
  const float* func = d.weights().data();
  const int n = int(d.size());
  vi lo = splati(0), hi = splati(n);
  if (d.guide().size() > 1) {
    const int g = int(d.guide().size()) - 1;
    const vi j = minInt(toInt(max(u, splat(0.0f)) * float(g)), splati(g - 1));
    // Distribution1D::guideThreshold(j) and (j + 1).
    const vf below = toFloat(j) / float(g), above = toFloat(j + 1) / float(g);
    const vi inside = ~(u < below) & (u < above);
    lo = simd::select(inside, gatherInts(d.guide().data(), j), lo);
    hi = simd::select(inside, gatherInts(d.guide().data(), j + 1), hi);
  }
  // std::upper_bound over cdf[1 + lo, 1 + hi): the bin is the index found, less one.
  vi i = upperBoundLanes(lo, hi - lo, u, [&](vi k) { return gatherFloats(cdf + 1, k); });
  i = minInt(i, splati(n - 1));
  for (vi empty = (i > 0) & (gatherFloats(func, i) == 0.0f); anyTrue(empty);
       empty = (i > 0) & (gatherFloats(func, i) == 0.0f))
    i = simd::select(empty, i - 1, i);
  const vf lower = gatherFloats(cdf, i), width = gatherFloats(cdf + 1, i) - lower;
  const vf du = simd::select(width > 0.0f, (u - lower) / width, splat(0.0f));
  const float total = d.total();
  *pdf = total > 0 ? gatherFloats(func, i) * float(n) / total : splat(0.0f);
  *bin = i;
  return min((toFloat(i) + du) / float(n), splat(0x1.fffffep-1f));
}

// Environment::sample of a map, in three stages, so that a batch can prefetch what each stage
// reads before running it on every group of lanes (Environment::sampleMany): the searches'
// state between stages.
struct MapSampleLanes {
  vf ux;           // the u the row's search inverts
  vf v, pdfV;      // the marginal's v and density (stage 1)
  vi row, lo, hi;  // the row and its guide range (stage 1)
  vf u, mapPdf;    // the sample in the map and its density there (stage 2)
  vi texel;        // its texel's first float in MapTables::texels (stage 2)
};

// Stage 1: the marginal (rows, v), then the row's guide range (Distribution2D::sample).
ILLUM_SIMD_INLINE void sampleRowLanes(const Environment::MapTables& m, vf ux, vf uy,
                                      MapSampleLanes* s) {
  const Distribution2D::Tables& t = m.distribution;
  s->ux = ux;
  s->v = sampleMarginalLanes(*t.marginal, uy, &s->pdfV, &s->row);
  const int g = int(t.guideSize), width = int(t.width);
  const vi j = minInt(toInt(max(ux, splat(0.0f)) * float(g)), splati(g - 1));
  const vf below = toFloat(j) / float(g), above = toFloat(j + 1) / float(g);
  const vi inside = ~(ux < below) & (ux < above);
  const vi guideAt = s->row * (g + 1) + j;
  s->lo = simd::select(inside, gatherInts(t.guide, guideAt), splati(0));
  s->hi = simd::select(inside, gatherInts(t.guide + 1, guideAt), splati(width));
}

// What stage 2 searches: every cache line of each lane's guide range of bins (up to eight, and
// its last). Prefetching only the range's first and middle bins left the search's second probe a
// miss in most searches (a guide range of a flat row spans four lines): 5% of a lookdev render.
ILLUM_SIMD_INLINE void prefetchRowSearch(const Environment::MapTables& m, const MapSampleLanes& s) {
  const int width = int(m.distribution.width);
  for (int k = 0; k < kWidth; ++k) {
    const float* row = m.distribution.bins + 2 * size_t(s.row[k]) * size_t(width);
    const float* first = row + 2 * s.lo[k];
    const float* last = row + 2 * std::max(s.hi[k] - 1, s.lo[k]);
    for (int line = 0; line < 8 && first + 16 * line <= last; ++line)
      __builtin_prefetch(first + 16 * line);
    __builtin_prefetch(last);
  }
}

// Stage 2: the row's search and Distribution2D::sampleInRow.
ILLUM_SIMD_INLINE void sampleInRowLanes(const Environment::MapTables& m, MapSampleLanes* s) {
  const Distribution2D::Tables& t = m.distribution;
  const int width = int(t.width);
  const vf ux = s->ux;
  const vi rowStart = s->row * width;
  // Bin k of the row: t.bins[2 (rowStart + k)] its cdf at the upper end, [... + 1] its weight.
  vi i = upperBoundLanes(s->lo, s->hi - s->lo, ux,
                         [&](vi k) { return gatherFloats(t.bins, (rowStart + k) * 2); });
  i = minInt(i, splati(width - 1));
  for (vi empty = (i > 0) & (gatherFloats(t.bins + 1, (rowStart + i) * 2) == 0.0f); anyTrue(empty);
       empty = (i > 0) & (gatherFloats(t.bins + 1, (rowStart + i) * 2) == 0.0f))
    i = simd::select(empty, i - 1, i);
  const vf upper = gatherFloats(t.bins, (rowStart + i) * 2);
  const vf lower = simd::select(
      i > 0, gatherFloats(t.bins, (rowStart + simd::select(i > 0, i - 1, i)) * 2), splat(0.0f));
  const vf binWidth = upper - lower;
  const vf du = simd::select(binWidth > 0.0f, (ux - lower) / binWidth, splat(0.0f));
  const vf total = gatherFloats(t.rowTotal, s->row);
  const vf weight = gatherFloats(t.bins + 1, (rowStart + i) * 2);
  const vf pdfU = simd::select(total > 0.0f, weight * float(width) / total, splat(0.0f));
  s->mapPdf = s->pdfV * pdfU;
  s->u = min((toFloat(i) + du) / float(width), splat(0x1.fffffep-1f));
  const vi tx = minInt(toInt(s->u * float(m.width)), splati(m.width - 1));
  const vi ty = minInt(toInt(s->v * float(m.height)), splati(m.height - 1));
  s->texel = (ty * m.width + tx) * 3;
}

// Stage 3 (Environment::finishSample): the sampled texel's radiance, the direction and the
// solid-angle density where ok (else the lane's sample() returns false).
ILLUM_SIMD_INLINE void finishSampleLanes(const Environment::MapTables& m, const MapSampleLanes& s,
                                         vf direction[3], vf radiance[3], vf* pdf, vi* ok) {
  radiance[0] = gatherFloats(m.texels, s.texel);
  radiance[1] = gatherFloats(m.texels + 1, s.texel);
  radiance[2] = gatherFloats(m.texels + 2, s.texel);
  vf st, ct, sp, cp;
  sincos(s.v * kPi, &st, &ct);
  sincos((s.u - 0.5f) * (2 * kPi), &sp, &cp);
  const vf mx = st * sp, my = ct, mz = -st * cp;
  direction[0] = m.cosRot * mx + m.sinRot * mz;
  direction[1] = my;
  direction[2] = -m.sinRot * mx + m.cosRot * mz;
  *ok = (s.mapPdf > 0.0f) & (st > 0.0f);
  *pdf = simd::select(*ok, s.mapPdf / (2 * kPi * kPi * st), splat(0.0f));
}

// Environment::sample for a map (not a uniform environment) for lanes (ux, uy): its
// direction and radiance (x, y, z and R, G, B) and solid-angle pdf where ok (else the lane's
// sample() returns false). The three stages in a row.
ILLUM_SIMD_INLINE void sampleEnvironmentLanes(const Environment::MapTables& m, vf ux, vf uy,
                                              vf direction[3], vf radiance[3], vf* pdf, vi* ok) {
  MapSampleLanes s;
  sampleRowLanes(m, ux, uy, &s);
  sampleInRowLanes(m, &s);
  finishSampleLanes(m, s, direction, radiance, pdf, ok);
}

// Environment::directionToUv, lane-parallel.
ILLUM_SIMD_INLINE void directionToUvLanes(const Environment::MapTables& m, const vf d[3], vf* u,
                                          vf* v) {
  const vf mx = m.cosRot * d[0] - m.sinRot * d[2], my = d[1],
           mz = m.sinRot * d[0] + m.cosRot * d[2];
  const vf phi = atan2(mx, -mz);
  const vf theta = acos(min(max(my, splat(-1.0f)), splat(1.0f)));
  vf x = 0.5f + phi * kInv2Pi;
  vf below = toFloat(toInt(x));  // floor: truncation, less one where that rounded up
  below = simd::select(below > x, below - 1.0f, below);
  x = x - below;
  *u = min(x, splat(0x1.fffffep-1f));
  *v = min(theta * kInvPi, splat(0x1.fffffep-1f));
}

// Environment::radiance(direction, &pdf) for a map, lane-parallel: the radiance (R, G, B) of
// the texel each direction looks at and the density of sampling that direction.
ILLUM_SIMD_INLINE void environmentRadianceAt(const Environment::MapTables& m, vf u, vf v,
                                             vf radiance[3], vf* pdf);
ILLUM_SIMD_INLINE void environmentRadianceLanes(const Environment::MapTables& m, const vf d[3],
                                                vf radiance[3], vf* pdf) {
  vf u, v;
  directionToUvLanes(m, d, &u, &v);
  environmentRadianceAt(m, u, v, radiance, pdf);
}

// The texel and the bin a map position's lookup reads (environmentRadianceAt), asked for ahead
// of it: on a large map both are cache misses, which a batch's lookups then overlap.
ILLUM_SIMD_INLINE void prefetchRadianceAt(const Environment::MapTables& m, vf u, vf v) {
  const vi tx = minInt(toInt(u * float(m.width)), splati(m.width - 1));
  const vi ty = minInt(toInt(v * float(m.height)), splati(m.height - 1));
  const vi texel = ty * m.width + tx;  // the distribution's bins are the texels
  for (int k = 0; k < kWidth; ++k) {
    __builtin_prefetch(m.texels + 3 * texel[k]);
    __builtin_prefetch(m.distribution.bins + 2 * texel[k]);
  }
}

// environmentRadianceLanes for the map position (u, v) of the directions.
ILLUM_SIMD_INLINE void environmentRadianceAt(const Environment::MapTables& m, vf u, vf v,
                                             vf radiance[3], vf* pdf) {
  const vi tx = minInt(toInt(u * float(m.width)), splati(m.width - 1));
  const vi ty = minInt(toInt(v * float(m.height)), splati(m.height - 1));
  const vi texel = (ty * m.width + tx) * 3;
  radiance[0] = gatherFloats(m.texels, texel);
  radiance[1] = gatherFloats(m.texels + 1, texel);
  radiance[2] = gatherFloats(m.texels + 2, texel);
  // Environment::pdfAt: Distribution2D::pdf over 2 pi^2 sin(theta).
  const Distribution2D::Tables& t = m.distribution;
  const Distribution1D& marginal = *t.marginal;
  const int width = int(t.width), height = int(t.height), rows = int(marginal.size());
  const vi row = minInt(toInt(max(v, splat(0.0f)) * float(height)), splati(height - 1));
  const vi column = minInt(toInt(max(u, splat(0.0f)) * float(width)), splati(width - 1));
  const vf total = gatherFloats(t.rowTotal, row);
  const vf weight = gatherFloats(t.bins + 1, (row * width + column) * 2);
  const vf pdfU = simd::select(total > 0.0f, weight * float(width) / total, splat(0.0f));
  const vi bin = minInt(toInt(max(v, splat(0.0f)) * float(rows)), splati(rows - 1));
  const float marginalTotal = marginal.total();
  const vf pdfV = marginalTotal > 0
                      ? gatherFloats(marginal.weights().data(), bin) * float(rows) / marginalTotal
                      : splat(0.0f);
  vf sinTheta, cosTheta;
  sincos(v * kPi, &sinTheta, &cosTheta);
  *pdf = simd::select(sinTheta > 0.0f, pdfV * pdfU / (2 * kPi * kPi * sinTheta), splat(0.0f));
}

}  // namespace illum::simd
