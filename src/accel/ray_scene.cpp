#include "accel/ray_scene.h"

#include <embree3/rtcore.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace illum {

struct RayScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
};

namespace {
// Embree reports errors through a C callback; exceptions must not cross it, so the message is
// kept and raised after the call that caused it (out of memory while building, mostly).
thread_local std::string lastEmbreeError;
void embreeError(void*, RTCError code, const char* message) {
  lastEmbreeError = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}
void throwIfEmbreeFailed() {
  if (!lastEmbreeError.empty()) {
    std::string m = std::move(lastEmbreeError);
    lastEmbreeError.clear();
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
  // Embree-owned buffers are padded as its SIMD loads require.
  if (!geom) throwIfEmbreeFailed();
  void* vb = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                     sizeof(Vec3f), positions.size());
  std::memcpy(vb, positions.data(), positions.size() * sizeof(Vec3f));
  void* ib = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                     3 * sizeof(uint32_t), indices.size() / 3);
  std::memcpy(ib, indices.data(), indices.size() * sizeof(uint32_t));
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
