#include "texture/displacement.h"

#include <fmt/format.h>

#include <cmath>
#include <unordered_map>

namespace illum {

namespace {

// Division by the length (not multiplication by its inverse) keeps axis-aligned unit vectors
// exact, so a flat plane moves by exactly its height.
Vec3f unitOr(const Vec3f& v, const Vec3f& fallback) {
  float len2 = lengthSquared(v);
  if (!(len2 > 0.0f) || !std::isfinite(len2)) return fallback;
  return v / std::sqrt(len2);
}

uint64_t edgeKey(uint32_t a, uint32_t b) {
  return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a;
}

}  // namespace

int displacementSegments(float rate) {
  if (!std::isfinite(rate) || rate <= 0.0f) return 1;
  float n = std::round(float(kDisplacementBaseSegments) * rate);
  return int(std::clamp(n, 1.0f, float(kDisplacementMaxSegments)));
}

TriangleMesh displaceMesh(const TriangleMesh& mesh,
                          const std::vector<MaterialDisplacement>& perMaterial,
                          const HeightFunction& height, Diagnostics& diagnostics,
                          size_t maxTriangles, DisplacementStats* stats) {
  const size_t ntri = mesh.triangleCount();
  auto materialOf = [&](size_t t) -> uint32_t {
    return t < mesh.materialIds.size() ? mesh.materialIds[t] : 0u;
  };
  auto hasUv = [&](size_t t) {
    if (mesh.texcoordIndices.size() < 3 * (t + 1)) return false;
    for (int k = 0; k < 3; ++k)
      if (mesh.texcoordIndices[3 * t + k] < 0) return false;
    return true;
  };

  std::vector<char> affected(ntri, 0);
  size_t count = 0;
  float maxRate = 0;
  for (size_t t = 0; t < ntri; ++t) {
    uint32_t m = materialOf(t);
    if (m < perMaterial.size() && perMaterial[m].enabled && hasUv(t)) {
      affected[t] = 1;
      ++count;
      maxRate = std::max(maxRate, perMaterial[m].rate);
    }
  }
  DisplacementStats local;
  DisplacementStats& st = stats ? *stats : local;
  st = {};
  if (count == 0 || !height) return mesh;

  int N = displacementSegments(maxRate);
  const size_t unaffected = ntri - count;
  const size_t budget = maxTriangles > unaffected ? maxTriangles - unaffected : 0;
  if (count * size_t(N) * size_t(N) > budget) {
    int capped = int(std::floor(std::sqrt(double(budget) / double(count))));
    capped = std::clamp(capped, 1, N);
    diagnostics.warn(fmt::format("disp: tessellation capped at {} segments per edge (asked {}) to "
                                 "stay within {} triangles",
                                 capped, N, maxTriangles),
                     "displacement-cap");
    N = capped;
    st.capped = true;
  }
  st.segments = N;
  st.trianglesDisplaced = count;

  TriangleMesh out;
  out.positions = mesh.positions;
  out.normals = mesh.normals;
  out.texcoords = mesh.texcoords;
  out.vertexColors = mesh.vertexColors;
  const bool hasColors = !mesh.vertexColors.empty();
  const bool hasNormalIdx = mesh.normalIndices.size() >= 3 * ntri;
  const size_t outTris = unaffected + count * size_t(N) * size_t(N);
  out.indices.reserve(outTris * 3);
  out.normalIndices.reserve(outTris * 3);
  out.texcoordIndices.reserve(outTris * 3);
  out.materialIds.reserve(outTris);
  out.faceIds.reserve(outTris);
  out.objectNames = mesh.objectNames;
  if (!mesh.objectIds.empty()) out.objectIds.reserve(outTris);
  auto objectOf = [&](size_t t) { return t < mesh.objectIds.size() ? mesh.objectIds[t] : 0u; };

  std::vector<char> moved(mesh.positions.size(), 0);
  std::unordered_map<uint64_t, uint32_t> posEdges, texEdges;  // edge → first of its N−1 points
  std::vector<uint32_t> gridPos, gridTex;
  std::vector<char> displacedTri;  // per output triangle: belongs to a displaced region
  displacedTri.reserve(outTris);

  auto gridAt = [N](int i, int j) { return size_t(j) * size_t(N + 1) + size_t(i); };

  for (size_t t = 0; t < ntri; ++t) {
    if (!affected[t]) {
      for (int k = 0; k < 3; ++k) {
        out.indices.push_back(mesh.indices[3 * t + k]);
        out.normalIndices.push_back(hasNormalIdx ? mesh.normalIndices[3 * t + k] : -1);
        out.texcoordIndices.push_back(
            mesh.texcoordIndices.size() > 3 * t + k ? mesh.texcoordIndices[3 * t + k] : -1);
      }
      out.materialIds.push_back(materialOf(t));
      out.faceIds.push_back(t < mesh.faceIds.size() ? mesh.faceIds[t] : 0u);
      if (!mesh.objectIds.empty()) out.objectIds.push_back(objectOf(t));
      displacedTri.push_back(0);
      continue;
    }
    const uint32_t mat = materialOf(t);
    const float scale = perMaterial[mat].scale;
    const uint32_t p[3] = {mesh.indices[3 * t], mesh.indices[3 * t + 1], mesh.indices[3 * t + 2]};
    const uint32_t tx[3] = {uint32_t(mesh.texcoordIndices[3 * t]),
                            uint32_t(mesh.texcoordIndices[3 * t + 1]),
                            uint32_t(mesh.texcoordIndices[3 * t + 2])};
    const Vec3f P[3] = {mesh.positions[p[0]], mesh.positions[p[1]], mesh.positions[p[2]]};
    const Vec3f T[3] = {mesh.texcoords[tx[0]], mesh.texcoords[tx[1]], mesh.texcoords[tx[2]]};
    const Vec3f ng = unitOr(cross(P[1] - P[0], P[2] - P[0]), Vec3f(0, 0, 1));
    Vec3f Nc[3];
    for (int k = 0; k < 3; ++k) {
      int ni = hasNormalIdx ? mesh.normalIndices[3 * t + k] : -1;
      Nc[k] = (ni >= 0 && size_t(ni) < mesh.normals.size()) ? mesh.normals[size_t(ni)] : ng;
    }
    Vec3f C[3];
    if (hasColors)
      for (int k = 0; k < 3; ++k) C[k] = mesh.vertexColors[p[k]];

    // The displaced position at barycentric grid point (i, j): a weight (N−i−j)/N, b i/N, c j/N.
    auto bary = [N](int i, int j) {
      float wb = float(i) / float(N), wc = float(j) / float(N);
      return Vec3f(1.0f - wb - wc, wb, wc);
    };
    auto displaced = [&](const Vec3f& w) {
      Vec3f pos = P[0] * w.x + P[1] * w.y + P[2] * w.z;
      Vec3f uvw = T[0] * w.x + T[1] * w.y + T[2] * w.z;
      Vec3f n = unitOr(Nc[0] * w.x + Nc[1] * w.y + Nc[2] * w.z, ng);
      float h = height(mat, uvw, pos, n);
      if (!std::isfinite(h)) h = 0.0f;
      return pos + n * (scale * h);
    };
    auto newPosition = [&](const Vec3f& w) {
      out.positions.push_back(displaced(w));
      if (hasColors) out.vertexColors.push_back(C[0] * w.x + C[1] * w.y + C[2] * w.z);
      return uint32_t(out.positions.size() - 1);
    };
    auto newTexcoord = [&](const Vec3f& w) {
      out.texcoords.push_back(T[0] * w.x + T[1] * w.y + T[2] * w.z);
      return uint32_t(out.texcoords.size() - 1);
    };

    // Corner k of the triangle, and the grid point of step s (0..N) from corner a to corner b.
    static const int cornerIJ[3][2] = {{0, 0}, {1, 0}, {0, 1}};
    auto ijOf = [N](int corner, int& i, int& j) {
      i = cornerIJ[corner][0] * N;
      j = cornerIJ[corner][1] * N;
    };

    gridPos.assign(size_t(N + 1) * size_t(N + 1), 0);
    gridTex.assign(size_t(N + 1) * size_t(N + 1), 0);
    for (int k = 0; k < 3; ++k) {
      int i, j;
      ijOf(k, i, j);
      if (!moved[p[k]]) {
        moved[p[k]] = 1;
        Vec3f w(k == 0 ? 1.0f : 0.0f, k == 1 ? 1.0f : 0.0f, k == 2 ? 1.0f : 0.0f);
        out.positions[p[k]] = displaced(w);
      }
      gridPos[gridAt(i, j)] = p[k];
      gridTex[gridAt(i, j)] = tx[k];
    }
    // Edges (a→b, a→c, b→c); points on them shared through the edge maps, ordered from the
    // smaller index to the larger so both triangles of an edge agree.
    const int edges[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    for (const auto& e : edges) {
      int i0, j0, i1, j1;
      ijOf(e[0], i0, j0);
      ijOf(e[1], i1, j1);
      auto stepIJ = [&](int s, int& i, int& j) {
        i = i0 + (i1 - i0) / N * s;
        j = j0 + (j1 - j0) / N * s;
      };
      auto share = [&](std::unordered_map<uint64_t, uint32_t>& map, uint32_t a, uint32_t b,
                       auto&& make, std::vector<uint32_t>& grid) {
        if (N < 2) return;
        auto [it, inserted] = map.try_emplace(edgeKey(a, b), 0u);
        if (inserted) {
          // Create the N−1 points in the canonical (small → large index) order.
          uint32_t first = 0;
          for (int s = 1; s < N; ++s) {
            int ss = a < b ? s : N - s, i, j;
            stepIJ(ss, i, j);
            uint32_t idx = make(bary(i, j));
            if (s == 1) first = idx;
          }
          it->second = first;
        }
        for (int s = 1; s < N; ++s) {
          int i, j;
          stepIJ(s, i, j);
          int canon = a < b ? s : N - s;
          grid[gridAt(i, j)] = it->second + uint32_t(canon - 1);
        }
      };
      share(posEdges, p[e[0]], p[e[1]], newPosition, gridPos);
      share(texEdges, tx[e[0]], tx[e[1]], newTexcoord, gridTex);
    }
    // Interior points belong to this triangle alone.
    for (int j = 1; j < N; ++j)
      for (int i = 1; i + j < N; ++i) {
        Vec3f w = bary(i, j);
        gridPos[gridAt(i, j)] = newPosition(w);
        gridTex[gridAt(i, j)] = newTexcoord(w);
      }
    // N² sub-triangles with the orientation of (a, b, c).
    auto emit = [&](int i0, int j0, int i1, int j1, int i2, int j2) {
      out.indices.push_back(gridPos[gridAt(i0, j0)]);
      out.indices.push_back(gridPos[gridAt(i1, j1)]);
      out.indices.push_back(gridPos[gridAt(i2, j2)]);
      out.texcoordIndices.push_back(int32_t(gridTex[gridAt(i0, j0)]));
      out.texcoordIndices.push_back(int32_t(gridTex[gridAt(i1, j1)]));
      out.texcoordIndices.push_back(int32_t(gridTex[gridAt(i2, j2)]));
      for (int k = 0; k < 3; ++k) out.normalIndices.push_back(-1);  // filled below
      out.materialIds.push_back(mat);
      out.faceIds.push_back(t < mesh.faceIds.size() ? mesh.faceIds[t] : 0u);
      if (!mesh.objectIds.empty()) out.objectIds.push_back(objectOf(t));
      displacedTri.push_back(1);
    };
    for (int j = 0; j < N; ++j)
      for (int i = 0; i + j < N; ++i) {
        emit(i, j, i + 1, j, i, j + 1);
        if (i + j < N - 1) emit(i + 1, j, i + 1, j + 1, i, j + 1);
      }
  }

  // Smooth normals over the displaced triangles: area-weighted face normals per position.
  std::unordered_map<uint32_t, Vec3f> accum;
  const size_t nout = out.indices.size() / 3;
  for (size_t t = 0; t < nout; ++t) {
    if (!displacedTri[t]) continue;
    const uint32_t* v = &out.indices[3 * t];
    Vec3f fn =
        cross(out.positions[v[1]] - out.positions[v[0]], out.positions[v[2]] - out.positions[v[0]]);
    for (int k = 0; k < 3; ++k) accum[v[k]] += fn;
  }
  std::unordered_map<uint32_t, int32_t> normalOf;
  for (size_t t = 0; t < nout; ++t) {
    if (!displacedTri[t]) continue;
    const uint32_t* v = &out.indices[3 * t];
    Vec3f fn = unitOr(
        cross(out.positions[v[1]] - out.positions[v[0]], out.positions[v[2]] - out.positions[v[0]]),
        Vec3f(0, 0, 1));
    for (int k = 0; k < 3; ++k) {
      auto [it, inserted] = normalOf.try_emplace(v[k], 0);
      if (inserted) {
        out.normals.push_back(unitOr(accum[v[k]], fn));
        it->second = int32_t(out.normals.size() - 1);
      }
      out.normalIndices[3 * t + k] = it->second;
    }
  }
  return out;
}

}  // namespace illum
