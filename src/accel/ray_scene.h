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

// Ray masks: a ray meets a geometry when their masks share a bit. Every geometry has mask
// kRaySeesEverything but the one addTriangles() gives a mesh's hidden triangles.
inline constexpr uint32_t kRaySeesEverything = 0xffffffffu;
inline constexpr uint32_t kRaySkipsHidden = 1u;  // every geometry but the hidden triangles'
inline constexpr uint32_t kHiddenGeometryMask = 2u;

// Rays of a batch in structure-of-arrays form (the wavefront integrator's layout): element i of
// each array belongs to ray i. Queries take a list of ray ids, so inactive rays need no copy.
struct RayArrays {
  float *ox, *oy, *oz;  // origins
  float *dx, *dy, *dz;  // unit directions
  float* tMax;
  const uint32_t* mask = nullptr;  // per ray, for intersections (null: kRaySeesEverything)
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
  // The same with the triangles whose hidden[t] is non-zero in an Embree geometry of their own
  // (mask kHiddenGeometryMask), which rays of mask kRaySkipsHidden pass through without a test
  // (illum 10 mattes, which only a camera ray's first hit sees). Hits on them are reported as
  // the mesh's: the returned geometry id, the triangle's index in `indices`. When the hidden
  // triangles are one run and `positions` has its spare element, the geometries share ranges
  // of `indices` (which must then stay alive and unchanged, as for addTriangles); otherwise
  // both index arrays are copies (the mesh's keeps each hidden triangle as a degenerate one,
  // which nothing hits, so that its primitive ids are the triangles' own).
  uint32_t addTriangles(const std::vector<Vec3f>& positions, const std::vector<uint32_t>& indices,
                        const std::vector<uint8_t>& hidden);
  uint32_t addSpheres(const std::vector<Vec3f>& centers, const std::vector<float>& radii);
  // highQuality: RTC_BUILD_QUALITY_HIGH for final renders. Under the robust flag, which commit()
  // always sets, Embree 3.13 builds its Pluecker triangles (bvh8.triangle4v) with the binned
  // SAH builder whatever the quality: the spatial-split builder serves only its fast mode.
  void commit(bool highQuality);
  // The mask of every occlusion query's rays (ANDed with a ray's own): kRaySkipsHidden lets
  // shadow rays through the hidden triangles. kRaySeesEverything by default.
  void setOcclusionMask(uint32_t mask) { occlusionMask_ = mask; }
  uint32_t occlusionMask() const { return occlusionMask_; }
  // The RTCScene, for bench/ray_replay.cpp only (recorded rays replayed through bare Embree),
  // and a bare Embree hit as the queries below report it (on a mesh's hidden triangles: the
  // mesh's geometry and triangle).
  void* embreeScene() const;
  RayHit reported(RayHit embreeHit) const;

  // Both return false (no hit, not occluded) for a ray that fails rayIsTraceable().
  bool intersect(const Vec3f& origin, const Vec3f& direction, float tMax, RayHit& hit,
                 uint32_t mask = kRaySeesEverything) const;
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
  uint32_t occlusionMask_ = kRaySeesEverything;
  bool anyHidden_ = false;  // some geometry reports its hits as another's
  void keepGeometry(uint32_t id, const GeometryData& data);
  // A triangle geometry of mask `mask` over `positions` (or over embreePositions, another
  // geometry's copy of them), its indices shared unless copyIndices; `report`: its hits'
  // reporting (GeometryData::primitiveIds).
  uint32_t attachTriangles(const std::vector<Vec3f>& positions, const Vec3f* embreePositions,
                           const uint32_t* indices, size_t triangles, bool copyIndices,
                           uint32_t mask, const GeometryData* report);
};

// Offsets a ray origin off a surface along the geometric normal (pointing to the side the ray
// leaves towards) by a few ULPs of the position, so that it never re-hits its own surface at any
// scene scale (Wächter & Binder, "A Fast and Robust Method for Avoiding Self-Intersection",
// Ray Tracing Gems, 2019).
Vec3f offsetRayOrigin(const Vec3f& p, const Vec3f& n);

}  // namespace illum
