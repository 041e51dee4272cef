#include "scene/mesh_builder.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <unordered_map>

#include "core/page_release.h"
#include "core/srgb.h"
#include "core/triangle_corners.h"
#include "scene/triangulate.h"

namespace illum {

namespace {

// Accumulators for generated normals: one per (position, smoothing group). Most positions see
// a single group, so the first one lives in flat arrays and only extra groups go to a map.
// The per-position arrays are allocated on first use: meshes without smoothing never pay for
// them.
class SmoothNormals {
 public:
  explicit SmoothNormals(size_t positions) : positions_(positions) {}

  int32_t slot(uint32_t position, int32_t group) {
    if (group_.empty()) {
      group_.assign(positions_, 0);
      slot_.assign(positions_, -1);
    }
    if (group_[position] == group) return slot_[position];
    if (group_[position] == 0) {
      group_[position] = group;
      slot_[position] = newSlot();
      return slot_[position];
    }
    uint64_t key = (uint64_t(position) << 32) | uint32_t(group);
    auto [it, inserted] = extra_.try_emplace(key, 0);
    if (inserted) it->second = newSlot();
    return it->second;
  }
  std::vector<Vec3f> sums;

 private:
  size_t positions_;
  std::vector<int32_t> group_;
  std::vector<int32_t> slot_;
  std::unordered_map<uint64_t, int32_t> extra_;
  int32_t newSlot() {
    sums.emplace_back(0.0f);
    return int32_t(sums.size() - 1);
  }
};

}  // namespace

void releaseObjBulkData(ObjData& obj) {
  auto release = [](auto& v) { std::decay_t<decltype(v)>().swap(v); };
  release(obj.positions);
  release(obj.weights);
  release(obj.vertexColors);
  release(obj.hasVertexColor);
  release(obj.texcoords);
  release(obj.normals);
  release(obj.corners);
  release(obj.faces);
  release(obj.pointIndices);
}

namespace {

// The faces and corners already triangulated, returned to the kernel a few MiB at a time
// (buildTriangleMeshReleasing). Corners are released only when the faces use them in order
// (as parsed), so that no later face reads a released one.
class ConsumedFaces {
 public:
  ConsumedFaces(ObjData* obj, bool cornersInOrder) : obj_(obj), cornersInOrder_(cornersInOrder) {
    if (obj_) {
      faces_ = reinterpret_cast<const char*>(obj_->faces.data());
      corners_ = reinterpret_cast<const char*>(obj_->corners.data());
    }
  }
  // Faces before `face` are done.
  void passed(size_t face) {
    if (!obj_ || face % kFaces != 0) return;
    faces_ =
        releaseConsumedPrefix(faces_, reinterpret_cast<const char*>(obj_->faces.data() + face), 0);
    if (cornersInOrder_ && face < obj_->faces.size()) {
      const Corner* next = obj_->corners.data() + obj_->faces[face].firstCorner;
      corners_ = releaseConsumedPrefix(corners_, reinterpret_cast<const char*>(next), 0);
    }
  }

 private:
  static constexpr size_t kFaces = size_t(1) << 14;  // about 700 KiB of faces, 500 of corners
  ObjData* obj_;
  bool cornersInOrder_;
  const char* faces_ = nullptr;
  const char* corners_ = nullptr;
};

// buildTriangleMesh; with `consume` (= &obj), obj's bulk data is released on the way.
TriangleMesh buildMesh(const ObjData& obj, const MeshBuildOptions& options, Bounds3f* boundsOut,
                       ObjData* consume) {
  TriangleMesh mesh;
  // One spare element: Embree may then read the positions in place (RayScene::addTriangles).
  // Consuming, the OBJ's positions are taken over at the end when they have that spare room.
  const size_t positionCount = obj.positions.size();
  const bool takePositions = consume && hasSpareElement(obj.positions);
  if (!takePositions) {
    mesh.positions.reserve(positionCount + 1);
    mesh.positions.assign(obj.positions.begin(), obj.positions.end());
  }
  if (!consume) mesh.texcoords = obj.texcoords;
  // Given normals first, normalised; zero-length ones are unusable (-1 at the corners).
  mesh.normals.reserve(obj.normals.size());
  std::vector<uint8_t> normalUsable(obj.normals.size());
  for (size_t i = 0; i < obj.normals.size(); ++i) {
    float l = length(obj.normals[i]);
    normalUsable[i] = l > 0 && std::isfinite(l);
    mesh.normals.push_back(normalUsable[i] ? obj.normals[i] / l : Vec3f(0.0f));
  }

  size_t triangleEstimate = 0;
  bool cornersInOrder = true;
  for (size_t fi = 0; fi < obj.faces.size(); ++fi) {
    const Face& f = obj.faces[fi];
    triangleEstimate += f.cornerCount - 2;
    if (fi > 0 && f.firstCorner < obj.faces[fi - 1].firstCorner + obj.faces[fi - 1].cornerCount)
      cornersInOrder = false;
  }
  ConsumedFaces consumed(consume, cornersInOrder);
  mesh.indices.reserve(triangleEstimate * 3);
  mesh.normalIndices.reserve(triangleEstimate * 3);
  mesh.texcoordIndices.reserve(triangleEstimate * 3);
  mesh.materialIds.reserve(triangleEstimate);
  mesh.faceIds.reserve(triangleEstimate);
  mesh.objectIds.reserve(triangleEstimate);
  // Object ids (model.h): `o` names first-come, then `g` sets, numbered from 1 in the order
  // the faces first use them.
  mesh.objectNames = {"(none)"};
  std::vector<uint32_t> idOfObject(obj.objectNames.size(), 0), idOfGroups(obj.groupSets.size(), 0);
  auto objectIdOf = [&](const ElementState& st) -> uint32_t {
    if (st.object >= 0 && size_t(st.object) < idOfObject.size()) {
      uint32_t& id = idOfObject[size_t(st.object)];
      if (!id) {
        id = uint32_t(mesh.objectNames.size());
        mesh.objectNames.push_back(obj.objectNames[size_t(st.object)]);
      }
      return id;
    }
    if (st.groupSet <= 0 || size_t(st.groupSet) >= idOfGroups.size()) return 0;
    uint32_t& id = idOfGroups[size_t(st.groupSet)];
    if (!id) {
      std::string name;
      for (const std::string& g : obj.groupSets[size_t(st.groupSet)])
        name += (name.empty() ? "" : " ") + g;
      id = uint32_t(mesh.objectNames.size());
      mesh.objectNames.push_back(name);
    }
    return id;
  };

  SmoothNormals smooth(obj.positions.size());
  // Per emitted corner: smoothing slot or -1; allocated at the first smoothed face.
  std::vector<int32_t> cornerSlot;
  bool anySmooth = false;
  std::vector<Vec3f> poly;
  std::vector<std::array<uint32_t, 3>> tris;
  std::vector<int32_t> faceSlots;
  Bounds3f bounds;
  // Vertices of the faces that need no geometry here, whose bounds are taken after the loop in
  // vertex order: on a large mesh a face's vertices are cache misses, and a plain triangle
  // needs them for nothing else. (Min and max of finite values do not depend on the order.)
  std::vector<uint8_t> boundsPending;

  for (size_t fi = 0; fi < obj.faces.size(); ++fi) {
    consumed.passed(fi);
    const Face& f = obj.faces[fi];
    const Corner* c = obj.corners.data() + f.firstCorner;
    const uint32_t n = f.cornerCount;
    const bool smoothFace = !f.hasNormals && f.state.smoothingGroup != 0;
    tris.clear();
    if (n == 3 && !smoothFace && !f.hasNormals) {
      if (boundsPending.empty()) boundsPending.assign(positionCount, 0);
      for (uint32_t k = 0; k < 3; ++k) boundsPending[size_t(c[k].v)] = 1;
      tris.push_back({0, 1, 2});  // as triangulatePolygon
    } else {
      poly.resize(n);
      for (uint32_t k = 0; k < n; ++k) {
        poly[k] = obj.positions[size_t(c[k].v)];
        bounds.extend(poly[k]);
      }
      triangulatePolygon(poly, tris);
    }

    const uint32_t object = objectIdOf(f.state);
    uint32_t material = 0;
    if (f.state.material >= 0 && size_t(f.state.material) < options.materialMap.size())
      material = options.materialMap[size_t(f.state.material)];

    // Smoothing (§1.9): without vn, corners of faces in group g > 0 get the angle-weighted
    // average of the facet normals of the faces sharing the position in the same group.
    if (smoothFace && !anySmooth) {
      anySmooth = true;
      cornerSlot.reserve(triangleEstimate * 3);
      cornerSlot.assign(mesh.indices.size(), -1);
    }
    if (smoothFace) {
      Vec3f fn = normalize(newellNormal(poly));
      faceSlots.resize(n);
      for (uint32_t k = 0; k < n; ++k) {
        int32_t s = smooth.slot(uint32_t(c[k].v), f.state.smoothingGroup);
        faceSlots[k] = s;
        Vec3f e0 = normalize(poly[(k + n - 1) % n] - poly[k]);
        Vec3f e1 = normalize(poly[(k + 1) % n] - poly[k]);
        float angle = std::acos(std::clamp(dot(e0, e1), -1.0f, 1.0f));
        if (std::isfinite(angle)) smooth.sums[size_t(s)] += fn * angle;
      }
    }
    // Supplied normals lie in the general direction of the winding normal (§1.5 `f`). Real
    // exports break this: a face whose usable normals all point against its winding is turned
    // over (its triangles emitted in reverse order), so that everything that depends on the
    // side (entering glass, one-sided emission, halo, the matte) follows the normals.
    bool flip = false;
    if (f.hasNormals) {
      const Vec3f fn = newellNormal(poly);
      int against = 0, usable = 0;
      for (uint32_t k = 0; k < n; ++k) {
        const int32_t vn = c[k].vn;
        if (vn < 0 || !normalUsable[size_t(vn)]) continue;
        ++usable;
        against += dot(obj.normals[size_t(vn)], fn) < 0;
      }
      flip = usable > 0 && against == usable && lengthSquared(fn) > 0;
      if (flip && options.windingFlips) ++*options.windingFlips;
    }
    static constexpr int kForward[3] = {0, 1, 2}, kReversed[3] = {0, 2, 1};
    const int* order = flip ? kReversed : kForward;
    for (const auto& t : tris) {
      for (int j = 0; j < 3; ++j) {
        const Corner& k = c[t[size_t(order[j])]];
        mesh.indices.push_back(uint32_t(k.v));
        mesh.texcoordIndices.push_back(f.hasTexcoords ? k.vt : -1);
        int32_t ni = -1;
        if (f.hasNormals && normalUsable[size_t(k.vn)]) ni = k.vn;
        mesh.normalIndices.push_back(ni);
        if (anySmooth) cornerSlot.push_back(smoothFace ? faceSlots[t[size_t(order[j])]] : -1);
      }
      mesh.materialIds.push_back(material);
      mesh.faceIds.push_back(uint32_t(fi));
      mesh.objectIds.push_back(object);
    }
  }

  for (size_t i = 0; i < boundsPending.size(); ++i)
    if (boundsPending[i]) bounds.extend(obj.positions[i]);

  // Generated normals are appended after the given ones; a zero sum stays faceted (-1).
  std::vector<int32_t> slotIndex(smooth.sums.size(), -1);
  for (size_t s = 0; s < smooth.sums.size(); ++s) {
    float l = length(smooth.sums[s]);
    if (l > 0 && std::isfinite(l)) {
      slotIndex[s] = int32_t(mesh.normals.size());
      mesh.normals.push_back(smooth.sums[s] / l);
    }
  }
  for (size_t i = 0; i < cornerSlot.size(); ++i)
    if (cornerSlot[i] >= 0) mesh.normalIndices[i] = slotIndex[size_t(cornerSlot[i])];

  if (!obj.vertexColors.empty()) {
    mesh.vertexColors.resize(positionCount, Vec3f(1.0f));
    for (size_t i = 0; i < positionCount; ++i) {
      bool has = i < obj.hasVertexColor.size() && obj.hasVertexColor[i];
      if (!has) continue;
      Vec3f c = obj.vertexColors[i];
      mesh.vertexColors[i] = options.srgbVertexColors ? Vec3f(srgbToLinear(std::max(c.x, 0.0f)),
                                                              srgbToLinear(std::max(c.y, 0.0f)),
                                                              srgbToLinear(std::max(c.z, 0.0f)))
                                                      : max(c, Vec3f(0.0f));
    }
  }
  if (boundsOut) *boundsOut = bounds;
  if (consume) {
    if (takePositions) mesh.positions = std::move(consume->positions);
    mesh.texcoords = std::move(consume->texcoords);
    releaseObjBulkData(*consume);
  }
  return mesh;
}

}  // namespace

TriangleMesh buildTriangleMesh(const ObjData& obj, const MeshBuildOptions& options,
                               Bounds3f* bounds) {
  return buildMesh(obj, options, bounds, nullptr);
}

TriangleMesh buildTriangleMeshReleasing(ObjData& obj, const MeshBuildOptions& options,
                                        Bounds3f* bounds) {
  return buildMesh(obj, options, bounds, &obj);
}

FaceTotals countFaces(const ObjData& obj, const MeshBuildOptions& options, size_t materialCount,
                      Bounds3f* boundsOut) {
  FaceTotals t;
  t.trianglesPerMaterial.assign(materialCount, 0);
  t.untexturedTrianglesPerMaterial.assign(materialCount, 0);
  auto slot = [&](int32_t material) -> size_t {
    size_t m = 0;
    if (material >= 0 && size_t(material) < options.materialMap.size())
      m = options.materialMap[size_t(material)];
    return m < materialCount ? m : 0;
  };
  Bounds3f bounds;
  for (const Face& f : obj.faces) {
    const size_t n = f.cornerCount - 2, m = slot(f.state.material);
    t.trianglesPerMaterial[m] += n;
    if (!f.hasTexcoords) t.untexturedTrianglesPerMaterial[m] += n;
    t.triangles += n;
    if (boundsOut)
      for (uint32_t k = 0; k < f.cornerCount; ++k)
        bounds.extend(obj.positions[size_t(obj.corners[f.firstCorner + k].v)]);
  }
  const ObjData::CountedFaces& c = obj.counted;
  t.faces = obj.faces.size() + c.faces;
  for (size_t i = 0; i < c.triangles.size(); ++i) {
    const size_t m = slot(int32_t(i) - 1);
    t.trianglesPerMaterial[m] += c.triangles[i];
    t.untexturedTrianglesPerMaterial[m] += c.trianglesWithoutTexcoords[i];
    t.triangles += c.triangles[i];
  }
  if (boundsOut) {
    for (size_t w = 0; w < c.positionsUsed.size(); ++w)
      for (uint64_t bits = c.positionsUsed[w]; bits; bits &= bits - 1)
        bounds.extend(obj.positions[w * 64 + size_t(std::countr_zero(bits))]);
    *boundsOut = bounds;
  }
  return t;
}

}  // namespace illum
