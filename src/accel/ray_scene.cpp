#include "accel/ray_scene.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include "accel/ray_recorder.h"

namespace illum {

struct RayScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
};

namespace {
// Embree reports errors through a C callback; exceptions must not cross it, so the message is
// kept and raised after the call that caused it (out of memory while building, mostly).
// A fixed buffer, not a std::string: a thread_local with a destructor registers it on first
// use under the dynamic loader's lock, so it would wait for any concurrent dlopen().
thread_local char lastEmbreeError[512];
void embreeError(void*, RTCError code, const char* message) {
  std::snprintf(lastEmbreeError, sizeof lastEmbreeError, "Embree error %d: %s", int(code),
                message ? message : "");
}
void throwIfEmbreeFailed() {
  if (lastEmbreeError[0]) {
    std::string m = lastEmbreeError;
    lastEmbreeError[0] = 0;
    throw std::runtime_error(m);
  }
}
}  // namespace

RayScene::RayScene() : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice("verbose=0");
  if (!impl_->device) throw std::runtime_error("cannot create an Embree device");
  rtcSetDeviceErrorFunction(impl_->device, embreeError, nullptr);
  impl_->scene = rtcNewScene(impl_->device);
}

RayScene::~RayScene() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

uint32_t RayScene::addTriangles(const std::vector<Vec3f>& positions,
                                const std::vector<uint32_t>& indices) {
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  if (!geom) throwIfEmbreeFailed();
  const size_t triangles = indices.size() / 3;
  static_assert(sizeof(Vec3f) == 3 * sizeof(float));
  if (positions.capacity() > positions.size()) {
    // Shared: Embree's 16-byte vertex loads stay inside the allocation (the spare element), so
    // a large mesh is not held twice.
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, positions.data(),
                               0, sizeof(Vec3f), positions.size());
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, indices.data(), 0,
                               3 * sizeof(uint32_t), triangles);
  } else {
    // Embree-owned buffers are padded as its SIMD loads require.
    void* vb = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                       sizeof(Vec3f), positions.size());
    if (vb) std::memcpy(vb, positions.data(), positions.size() * sizeof(Vec3f));
    void* ib = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                       3 * sizeof(uint32_t), triangles);
    if (ib) std::memcpy(ib, indices.data(), triangles * 3 * sizeof(uint32_t));
  }
  rtcCommitGeometry(geom);
  uint32_t id = rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  throwIfEmbreeFailed();
  return id;
}

uint32_t RayScene::addSpheres(const std::vector<Vec3f>& centers, const std::vector<float>& radii) {
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), centers.size()));
  for (size_t i = 0; i < centers.size(); ++i) {
    vb[4 * i + 0] = centers[i].x;
    vb[4 * i + 1] = centers[i].y;
    vb[4 * i + 2] = centers[i].z;
    vb[4 * i + 3] = radii[i];
  }
  rtcCommitGeometry(geom);
  uint32_t id = rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  throwIfEmbreeFailed();
  return id;
}

namespace {
// Rejects candidate hits on skipped triangles, so traversal looks further along the ray.
void skipOccluders(const RTCFilterFunctionNArguments* args) {
  const auto* skip = static_cast<const uint8_t*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i)
    if (args->valid[i] == -1 && skip[RTCHitN_primID(args->hit, args->N, i)]) args->valid[i] = 0;
}
}  // namespace

void RayScene::skipInOcclusion(uint32_t geometry, const uint8_t* skip) {
  RTCGeometry geom = rtcGetGeometry(impl_->scene, geometry);
  if (!geom) throwIfEmbreeFailed();
  rtcSetGeometryUserData(geom, const_cast<uint8_t*>(skip));
  rtcSetGeometryOccludedFilterFunction(geom, skipOccluders);
  rtcCommitGeometry(geom);
  throwIfEmbreeFailed();
}

void* RayScene::embreeScene() const { return impl_->scene; }

void RayScene::commit(bool highQuality) {
  rtcSetSceneBuildQuality(impl_->scene,
                          highQuality ? RTC_BUILD_QUALITY_HIGH : RTC_BUILD_QUALITY_MEDIUM);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcCommitScene(impl_->scene);
  throwIfEmbreeFailed();
}

bool rayIsTraceable(const Vec3f& o, const Vec3f& d, float tMax) {
  constexpr float kEmbreeLimit = 1.844e18f;  // Embree's FLT_LARGE
  for (int i = 0; i < 3; ++i)
    if (!(std::fabs(o[i]) <= kEmbreeLimit) || !(std::fabs(d[i]) <= kEmbreeLimit)) return false;
  return !std::isnan(tMax) && tMax >= 0;
}

bool RayScene::intersect(const Vec3f& o, const Vec3f& d, float tMax, RayHit& hit) const {
  if (!rayIsTraceable(o, d, tMax)) return false;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = o.x;
  rh.ray.org_y = o.y;
  rh.ray.org_z = o.z;
  rh.ray.dir_x = d.x;
  rh.ray.dir_y = d.y;
  rh.ray.dir_z = d.z;
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = tMax;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xffffffffu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit.status = RayHit::Status::Hit;
  hit.t = rh.ray.tfar;
  hit.geometry = rh.hit.geomID;
  hit.primitive = rh.hit.primID;
  hit.u = rh.hit.u;
  hit.v = rh.hit.v;
  return true;
}

bool RayScene::occluded(const Vec3f& o, const Vec3f& d, float tMax) const {
  if (!rayIsTraceable(o, d, tMax)) return false;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  ray.org_x = o.x;
  ray.org_y = o.y;
  ray.org_z = o.z;
  ray.dir_x = d.x;
  ray.dir_y = d.y;
  ray.dir_z = d.z;
  ray.tnear = 0.0f;
  ray.tfar = tMax;
  ray.time = 0.0f;
  ray.mask = 0xffffffffu;
  ray.id = 0;
  ray.flags = 0;
  rtcOccluded1(impl_->scene, &context, &ray);
  return ray.tfar < 0.0f;  // Embree sets tfar = -inf on a hit
}

namespace {
constexpr int kPacket = 16;

// Fills lanes [0, n) of a packet from rays ids[0, n); lanes whose ray Embree would reject are
// left invalid (valid[lane] = 0). Returns whether any lane is valid.
template <typename Packet>
bool fillPacket(Packet& r, int* valid, const RayArrays& rays, const uint32_t* ids, int n) {
  bool any = false;
  for (int k = 0; k < kPacket; ++k) {
    valid[k] = 0;
    if (k >= n) continue;
    const uint32_t i = ids[k];
    const Vec3f o(rays.ox[i], rays.oy[i], rays.oz[i]), d(rays.dx[i], rays.dy[i], rays.dz[i]);
    if (!rayIsTraceable(o, d, rays.tMax[i])) continue;
    valid[k] = -1;
    any = true;
    r.org_x[k] = o.x;
    r.org_y[k] = o.y;
    r.org_z[k] = o.z;
    r.dir_x[k] = d.x;
    r.dir_y[k] = d.y;
    r.dir_z[k] = d.z;
    r.tnear[k] = 0.0f;
    r.tfar[k] = rays.tMax[i];
    r.time[k] = 0.0f;
    r.mask[k] = 0xffffffffu;
    r.id[k] = 0;
    r.flags[k] = 0;
  }
  return any;
}
}  // namespace

void RayScene::intersect(const RayArrays& rays, const uint32_t* ids, int count, RayHit* hits,
                         bool coherent) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags =
      coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[kPacket];
  for (int start = 0; start < count; start += kPacket) {
    const int n = std::min(kPacket, count - start);
    const uint32_t* chunk = ids + start;
    const bool any = fillPacket(rh.ray, valid, rays, chunk, n);
    if (any) {
      for (int k = 0; k < kPacket; ++k) {
        rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, impl_->scene, &context, &rh);
    }
    for (int k = 0; k < n; ++k) {
      RayHit& hit = hits[chunk[k]];
      if (!valid[k]) {
        hit.status = RayHit::Status::Untraceable;
      } else if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) {
        hit.status = RayHit::Status::Miss;
      } else {
        hit.status = RayHit::Status::Hit;
        hit.t = rh.ray.tfar[k];
        hit.geometry = rh.hit.geomID[k];
        hit.primitive = rh.hit.primID[k];
        hit.u = rh.hit.u[k];
        hit.v = rh.hit.v[k];
      }
    }
  }
  if (RayRecorder* r = RayRecorder::active()) r->recordIntersect(rays, ids, count, hits, coherent);
}

void RayScene::occluded(const RayArrays& rays, const uint32_t* ids, int count,
                        uint8_t* blocked) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  alignas(64) RTCRay16 r;
  alignas(64) int valid[kPacket];
  for (int start = 0; start < count; start += kPacket) {
    const int n = std::min(kPacket, count - start);
    const uint32_t* chunk = ids + start;
    if (fillPacket(r, valid, rays, chunk, n)) rtcOccluded16(valid, impl_->scene, &context, &r);
    // Embree sets tfar = -inf on a hit; an untraceable ray carries no light, so it counts as
    // blocked.
    for (int k = 0; k < n; ++k) blocked[chunk[k]] = !valid[k] || r.tfar[k] < 0.0f;
  }
  if (RayRecorder* rec = RayRecorder::active()) rec->recordOccluded(rays, ids, count, blocked);
}

Vec3f offsetRayOrigin(const Vec3f& p, const Vec3f& n) {
  constexpr float kOrigin = 1.0f / 32.0f;
  constexpr float kFloatScale = 1.0f / 65536.0f;
  constexpr float kIntScale = 256.0f;
  Vec3f out;
  for (int i = 0; i < 3; ++i) {
    int32_t offset = int32_t(kIntScale * n[i]);
    int32_t bits = std::bit_cast<int32_t>(p[i]);
    float moved = std::bit_cast<float>(bits + (p[i] < 0 ? -offset : offset));
    out[i] = std::fabs(p[i]) < kOrigin ? p[i] + kFloatScale * n[i] : moved;
  }
  return out;
}

}  // namespace illum
