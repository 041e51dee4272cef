// Ray queries. This is the only place that sees Embree types (DESIGN.md §1).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/math.h"

namespace illum {

struct RayHit {
  enum class Status : uint8_t { Miss, Hit, Untraceable };
  Status status = Status::Miss;
  float t = 0;
  uint32_t geometry = 0;   // id returned by add*()
  uint32_t primitive = 0;  // triangle or sphere index within that geometry
  float u = 0, v = 0;      // barycentrics of vertices 1 and 2 (triangles)
};

// Whether Embree accepts the ray: finite origin and direction with components within its limit
// (about 1.8e18), and a tMax that is not NaN. Embree asserts (and aborts, even in Release) on
// anything else, so every query checks this first and treats an untraceable ray as a miss;
// integrators end such paths (scene/supported_range.h keeps valid scenes well inside).
bool rayIsTraceable(const Vec3f& origin, const Vec3f& direction, float tMax);

// Rays of a batch in structure-of-arrays form (the wavefront integrator's layout): element i of
// each array belongs to ray i. Queries take a list of ray ids, so inactive rays need no copy.
struct RayArrays {
  float *ox, *oy, *oz;  // origins
  float *dx, *dy, *dz;  // unit directions
  float* tMax;
};

struct GeometryData;  // ray_scene.cpp

class RayScene {
 public:
  RayScene();
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  // Returns the geometry id. Embree reads the vectors in place (no copy) when `positions` has
  // spare capacity (capacity() > size(): Embree's SIMD loads read up to 4 bytes past the last
  // vertex), so both vectors must then stay alive and unchanged while this RayScene exists;
  // without spare capacity the data is copied into Embree-owned buffers.
  uint32_t addTriangles(const std::vector<Vec3f>& positions, const std::vector<uint32_t>& indices);
  uint32_t addSpheres(const std::vector<Vec3f>& centers, const std::vector<float>& radii);
  // Occlusion queries (shadow rays) pass through the triangles of triangle geometry `geometry`
  // whose entry in skip[primitive] is non-zero (illum 10 shadow mattes, which let shadow rays
  // through unchanged); an Embree occlusion filter reads the table at query time, so it must
  // stay alive, and its entries may change between queries. Before commit().
  void skipInOcclusion(uint32_t geometry, const uint8_t* skip);
  // highQuality: RTC_BUILD_QUALITY_HIGH for final renders. Under the robust flag, which commit()
  // always sets, Embree 3.13 builds its Pluecker triangles (bvh8.triangle4v) with the binned
  // SAH builder whatever the quality: the spatial-split builder serves only its fast mode.
  void commit(bool highQuality);
  // The RTCScene, for bench/ray_replay.cpp only (recorded rays replayed through bare Embree).
  void* embreeScene() const;

  // Both return false (no hit, not occluded) for a ray that fails rayIsTraceable().
  bool intersect(const Vec3f& origin, const Vec3f& direction, float tMax, RayHit& hit) const;
  bool occluded(const Vec3f& origin, const Vec3f& direction, float tMax) const;

  // Batched queries in packets (Embree's hybrid packet traversal): for each id in
  // ids[0, count) the nearest hit of ray `id` goes to hits[id] (status Untraceable when the ray
  // fails rayIsTraceable), or whether anything blocks it to blocked[id] (an untraceable
  // shadow ray counts as blocked). `coherent`: the rays
  // start close together with similar directions (camera rays).
  void intersect(const RayArrays& rays, const uint32_t* ids, int count, RayHit* hits,
                 bool coherent) const;
  void occluded(const RayArrays& rays, const uint32_t* ids, int count, uint8_t* blocked) const;

  // The packet width of the batched queries: by default the widest this CPU's Embree traces
  // natively: 8 with AVX2 (its AVX-512 kernels are left out, ray_scene.cpp), else 4; wider
  // packets are split by Embree, and 1
  // queries one ray at a time. Hits are the same for every width and CPU: only the primitive
  // comes from Embree, t and the barycentrics are recomputed (accel/hit_refinement.h).
  // ILLUM_RAY_PACKET=1|4|8|16 in the environment sets the default (the identity tests); any
  // other value makes the constructor throw, naming it.
  int nativePacketWidth() const;
  int packetWidth() const { return packetWidth_; }
  void setPacketWidth(int width);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int packetWidth_ = 16;
  void keepGeometry(uint32_t id, const GeometryData& data);
};

// Offsets a ray origin off a surface along the geometric normal (pointing to the side the ray
// leaves towards) by a few ULPs of the position, so that it never re-hits its own surface at any
// scene scale (Wächter & Binder, "A Fast and Robust Method for Avoiding Self-Intersection",
// Ray Tracing Gems, 2019).
Vec3f offsetRayOrigin(const Vec3f& p, const Vec3f& n);

}  // namespace illum
