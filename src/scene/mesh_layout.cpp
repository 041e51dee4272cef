#include "scene/mesh_layout.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/page_release.h"

namespace illum {

namespace {

// The low 10 bits of x spread to every third bit (bit i to bit 3i).
uint32_t spreadBits(uint32_t x) {
  x &= 0x3ffu;
  x = (x | (x << 16)) & 0x030000ffu;
  x = (x | (x << 8)) & 0x0300f00fu;
  x = (x | (x << 4)) & 0x030c30c3u;
  x = (x | (x << 2)) & 0x09249249u;
  return x;
}

// Frees a vector's storage and first hands its pages back to the kernel: glibc keeps freed
// blocks of this size in its heap (its mmap threshold grows with the blocks freed), which would
// add them to the BVH build's peak that follows.
template <typename T>
void release(std::vector<T>& v) {
  releaseConsumedPages(v.data(), v.data() + v.capacity());
  std::vector<T>().swap(v);
}

template <typename Body>
void parallelBlocks(size_t n, const Body& body) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, size_t(1) << 14),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i != r.end(); ++i) body(i);
                    });
}

// Vertex ids sorted by their 30-bit Morton code, ties by id: a stable LSD radix sort of
// (code << 32 | id), ten bits a pass.
std::vector<uint32_t> mortonOrder(const std::vector<Vec3f>& positions) {
  const size_t n = positions.size();
  Bounds3f b;
  for (const Vec3f& p : positions) b.extend(p);
  const Vec3f extent = b.diagonal();
  const float largest = std::max({extent.x, extent.y, extent.z});
  // One scale for the three axes: cubic cells keep neighbourhoods compact.
  const float scale = largest > 0 ? 1023.0f / largest : 0.0f;
  std::vector<uint64_t> items(n), sorted(n);
  parallelBlocks(n, [&](size_t i) {
    uint32_t code = 0;
    for (int k = 0; k < 3; ++k) {
      // (Written so that a NaN, from an infinite coordinate, lands in cell 0: the range check
      // that rejects such meshes runs after the layout.)
      const float q = (positions[i][k] - b.lo[k]) * scale;
      code |= spreadBits(q >= 0 ? uint32_t(std::min(q, 1023.0f)) : 0u) << k;
    }
    items[i] = (uint64_t(code) << 32) | uint64_t(i);
  });
  for (int shift = 32; shift < 62; shift += 10) {
    uint32_t counts[1025] = {};
    for (uint64_t v : items) ++counts[((v >> shift) & 1023u) + 1];
    for (int d = 1; d <= 1024; ++d) counts[d] += counts[d - 1];
    for (uint64_t v : items) sorted[counts[(v >> shift) & 1023u]++] = v;
    items.swap(sorted);
  }
  std::vector<uint32_t> order(n);
  parallelBlocks(n, [&](size_t i) { order[i] = uint32_t(items[i]); });
  release(items);
  release(sorted);
  return order;
}

// out[t'] = in[order[t']] for N values per triangle; `in` then holds the result and `spare`
// the old storage (kept for the next array of this type, so no fresh pages are touched).
template <int N, typename T>
void gatherTriangles(std::vector<T>& in, const std::vector<uint32_t>& order,
                     std::vector<T>& spare) {
  if (in.size() != order.size() * N) return;  // empty: the render dropped it
  // One value throughout (no normals, one material): any order is the same array.
  if (std::all_of(in.begin(), in.end(), [&](const T& v) { return v == in.front(); })) return;
  spare.resize(in.size());
  parallelBlocks(order.size(), [&](size_t t) {
    const size_t from = size_t(order[t]) * N;
    for (int k = 0; k < N; ++k) spare[t * N + size_t(k)] = in[from + size_t(k)];
  });
  in.swap(spare);
}

}  // namespace

bool orderForLocality(TriangleMesh& mesh, size_t minTriangles) {
  const size_t triangles = mesh.triangleCount();
  const size_t vertices = mesh.positions.size();
  if (triangles < minTriangles || triangles < 2 || vertices < 2 || vertices > UINT32_MAX)
    return false;

  // Vertices: rank[old id] = new id.
  std::vector<uint32_t> vertexOrder = mortonOrder(mesh.positions);
  std::vector<uint32_t> rank(vertices);
  parallelBlocks(vertices, [&](size_t r) { rank[vertexOrder[r]] = uint32_t(r); });
  {
    std::vector<Vec3f> positions;
    positions.reserve(vertices + 1);  // Embree's spare element (RayScene::addTriangles)
    positions.resize(vertices);
    parallelBlocks(vertices, [&](size_t r) { positions[r] = mesh.positions[vertexOrder[r]]; });
    mesh.positions.swap(positions);
    release(positions);
    if (mesh.vertexColors.size() == vertices) {
      std::vector<Vec3f> colors(vertices);
      parallelBlocks(vertices, [&](size_t r) { colors[r] = mesh.vertexColors[vertexOrder[r]]; });
      mesh.vertexColors.swap(colors);
      release(colors);
    }
  }
  release(vertexOrder);

  // Triangles by their first vertex in the new order: a counting sort, stable.
  std::vector<uint32_t> key(triangles);
  parallelBlocks(triangles, [&](size_t t) {
    const uint32_t* c = &mesh.indices[3 * t];
    key[t] = std::min({rank[c[0]], rank[c[1]], rank[c[2]]});
  });
  std::vector<uint32_t> order(triangles);
  {
    std::vector<uint32_t> start(vertices + 1, 0);
    for (uint32_t k : key) ++start[size_t(k) + 1];
    for (size_t v = 1; v <= vertices; ++v) start[v] += start[v - 1];
    for (size_t t = 0; t < triangles; ++t) order[start[key[t]]++] = uint32_t(t);
    release(start);
  }

  // The old arrays' storage serves the next array of the same type and size (no fresh pages):
  // the key table for one value per triangle, the old indices for three.
  std::vector<uint32_t> spare1, spare3;
  spare1.swap(key);
  {
    std::vector<uint32_t> indices(3 * triangles);
    parallelBlocks(triangles, [&](size_t t) {
      const uint32_t* c = &mesh.indices[3 * size_t(order[t])];
      for (int k = 0; k < 3; ++k) indices[3 * t + size_t(k)] = rank[c[k]];
    });
    mesh.indices.swap(indices);
    spare3.swap(indices);
  }
  std::vector<int32_t> spareSigned3;
  gatherTriangles<3>(mesh.normalIndices, order, spareSigned3);
  gatherTriangles<3>(mesh.texcoordIndices, order, spareSigned3);
  gatherTriangles<1>(mesh.materialIds, order, spare1);
  gatherTriangles<1>(mesh.faceIds, order, spare1);
  gatherTriangles<1>(mesh.objectIds, order, spare1);
  release(spare1);
  release(spare3);
  release(spareSigned3);
  release(order);
  release(rank);
  return true;
}

}  // namespace illum
