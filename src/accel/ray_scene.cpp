#include "accel/ray_scene.h"

#include <embree3/rtcore.h>
#include <immintrin.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

#include "accel/embree_packet.h"
#include "accel/hit_refinement.h"
#include "accel/ray_recorder.h"
#include "core/simd.h"
#include "core/triangle_corners.h"

namespace illum {

constexpr float kEmbreeRayLimit = 1.844e18f;  // Embree's FLT_LARGE (rayIsTraceable)

// What refineHit needs of each geometry: its vertex and index arrays (the caller's when
// shared, else Embree's copies), or its spheres (x, y, z, radius).
struct GeometryData {
  const Vec3f* positions = nullptr;
  const uint32_t* indices = nullptr;
  const float* spheres = nullptr;
  // A part of a mesh (addTriangles with `hidden`): hits are reported as geometry reportAs,
  // primitive primitiveIds[primitive], or primitive + primitiveOffset without a table.
  bool reports = false;
  const uint32_t* primitiveIds = nullptr;
  uint32_t primitiveOffset = 0;
  uint32_t reportAs = 0;
  uint32_t meshPrimitive(uint32_t p) const {
    return primitiveIds ? primitiveIds[p] : p + primitiveOffset;
  }
};

constexpr uint32_t kNoReport = 0xffffffffu;

struct RayScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<GeometryData> geometries;             // by geometry id
  std::vector<std::vector<uint32_t>> primitiveIds;  // what GeometryData::primitiveIds point to
};

namespace {

// A hit as the caller knows it: on a mesh's hidden triangles, the mesh's own geometry and
// triangle (after the refinement, which reads the hidden geometry's own corners).
inline void reportHit(const std::vector<GeometryData>& geometries, RayHit& hit) {
  const GeometryData& g = geometries[hit.geometry];
  if (!g.reports) return;
  hit.primitive = g.meshPrimitive(hit.primitive);
  hit.geometry = g.reportAs;
}

// Lane `lane` of `h`: the ray and the corners of triangle `primitive` of geometry `g`.
void gatherTriangle(TriangleHits& h, int lane, const GeometryData& g, uint32_t primitive,
                    const Vec3f& o, const Vec3f& d) {
  const uint32_t* tri = g.indices + 3 * size_t(primitive);
  h.setRay(lane, o, d);
  h.setCorners(lane, g.positions[tri[0]], g.positions[tri[1]], g.positions[tri[2]]);
}

// Only the primitive is taken from Embree: t, u and v are recomputed (accel/hit_refinement.h),
// so that hits are the same on every CPU and for every packet width.
void refineHit(const GeometryData& g, const Vec3f& o, const Vec3f& d, RayHit& hit) {
  if (g.indices) {
    TriangleHits h;
    gatherTriangle(h, 0, g, hit.primitive, o, d);
    refineTriangleHits(h, 1);
    if (h.ok[0]) hit.t = h.t[0], hit.u = h.u[0], hit.v = h.v[0];
  } else if (g.spheres) {
    refineSphereHit(o, d, g.spheres + 4 * size_t(hit.primitive), hit.t);
  }
}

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
  // Embree's kernels stop at AVX2: its AVX-512 kernels choose other triangles than its AVX2
  // ones where a ray passes a rounding error from an edge (the refinement recomputes t, u and v,
  // not the triangle), so a golden image made on an AVX2 machine failed on an AVX-512 one (1.8%
  // of the spec-materials sheet's pixels). On Zen 4 the two cost the same time (bench/README.md).
  impl_->device = rtcNewDevice("verbose=0,max_isa=avx2");
  if (!impl_->device) throw std::runtime_error("cannot create an Embree device");
  rtcSetDeviceErrorFunction(impl_->device, embreeError, nullptr);
  impl_->scene = rtcNewScene(impl_->device);
  packetWidth_ = nativePacketWidth();
  // ILLUM_RAY_PACKET=1|4|8|16 forces a width (the cross-width identity tests).
  if (const char* w = std::getenv("ILLUM_RAY_PACKET")) {
    const std::string_view v(w);
    if (v != "1" && v != "4" && v != "8" && v != "16")
      throw std::runtime_error("ILLUM_RAY_PACKET=" + std::string(v) +
                               ": the ray packet width must be 1, 4, 8 or 16");
    setPacketWidth(std::atoi(w));
  }
}

int RayScene::nativePacketWidth() const {
  if (rtcGetDeviceProperty(impl_->device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED)) return 16;
  if (rtcGetDeviceProperty(impl_->device, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED)) return 8;
  return 4;
}

RayScene::~RayScene() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

uint32_t RayScene::addTriangles(const std::vector<Vec3f>& positions,
                                const std::vector<uint32_t>& indices) {
  return attachTriangles(positions, nullptr, indices.data(), indices.size() / 3, false,
                         kRaySeesEverything, nullptr);
}

uint32_t RayScene::addTriangles(const std::vector<Vec3f>& positions,
                                const std::vector<uint32_t>& indices,
                                const std::vector<uint8_t>& hidden) {
  const size_t triangles = indices.size() / 3;
  // One run of hidden triangles [first, last) (a ground or shadow catcher is one object, often
  // the last): the mesh's own index array is shared in up to three ranges, each attached as its
  // own geometry; the first is the mesh's id, the others report their hits as it, with their
  // offset. No copy.
  size_t first = triangles, last = 0, runs = 0;
  for (size_t t = 0; t < std::min(triangles, hidden.size()); ++t) {
    if (!hidden[t]) continue;
    if (t == 0 || !hidden[t - 1]) ++runs;
    first = std::min(first, t);
    last = t + 1;
  }
  if (runs == 0) return addTriangles(positions, indices);
  if (runs == 1 && hasSpareElement(positions)) {
    uint32_t mesh = kNoReport;
    auto range = [&](size_t begin, size_t end, uint32_t mask) {
      const uint32_t id = attachTriangles(positions, nullptr, indices.data() + 3 * begin,
                                          end - begin, false, mask, nullptr);
      if (mesh == kNoReport) mesh = id;
      GeometryData& g = impl_->geometries[id];
      g.reports = begin > 0 || id != mesh;
      g.primitiveOffset = uint32_t(begin);
      g.reportAs = mesh;
    };
    if (first > 0) range(0, first, kRaySeesEverything);
    if (last < triangles) range(last, triangles, kRaySeesEverything);
    range(first, last, kHiddenGeometryMask);
    anyHidden_ = true;
    return mesh;
  }
  std::vector<uint32_t> visible(indices.begin(), indices.begin() + 3 * triangles), apart, ids;
  for (size_t t = 0; t < std::min(triangles, hidden.size()); ++t) {
    if (!hidden[t]) continue;
    apart.insert(apart.end(), &indices[3 * t], &indices[3 * t] + 3);
    ids.push_back(uint32_t(t));
    visible[3 * t + 1] = visible[3 * t + 2] = visible[3 * t];  // a point: never hit
  }
  const uint32_t mesh = attachTriangles(positions, nullptr, visible.data(), triangles, true,
                                        kRaySeesEverything, nullptr);
  const Vec3f* meshPositions = impl_->geometries[mesh].positions;
  impl_->primitiveIds.push_back(std::move(ids));
  const std::vector<uint32_t>& kept = impl_->primitiveIds.back();
  GeometryData report;
  report.reports = true;
  report.primitiveIds = kept.data();
  report.reportAs = mesh;
  attachTriangles(positions, meshPositions, apart.data(), kept.size(), true, kHiddenGeometryMask,
                  &report);
  anyHidden_ = true;
  return mesh;
}

uint32_t RayScene::attachTriangles(const std::vector<Vec3f>& positions,
                                   const Vec3f* embreePositions, const uint32_t* indices,
                                   size_t triangles, bool copyIndices, uint32_t mask,
                                   const GeometryData* report) {
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  if (!geom) throwIfEmbreeFailed();
  static_assert(sizeof(Vec3f) == 3 * sizeof(float));
  GeometryData data;
  if (report) data = *report;
  if (embreePositions || hasSpareElement(positions)) {
    // Shared: Embree's 16-byte vertex loads stay inside the allocation (the spare element, or
    // the padding of another geometry's Embree-owned copy), so a large mesh is not held twice.
    const Vec3f* p = embreePositions ? embreePositions : positions.data();
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, p, 0,
                               sizeof(Vec3f), positions.size());
    data.positions = p;
  } else {
    // Embree-owned buffers are padded as its SIMD loads require.
    void* vb = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                       sizeof(Vec3f), positions.size());
    if (vb) std::memcpy(vb, positions.data(), positions.size() * sizeof(Vec3f));
    data.positions = static_cast<const Vec3f*>(vb);
  }
  if (!copyIndices && hasSpareElement(positions)) {
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, indices, 0,
                               3 * sizeof(uint32_t), triangles);
    data.indices = indices;
  } else {
    void* ib = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                       3 * sizeof(uint32_t), triangles);
    if (ib) std::memcpy(ib, indices, triangles * 3 * sizeof(uint32_t));
    data.indices = static_cast<const uint32_t*>(ib);
  }
  rtcSetGeometryMask(geom, mask);
  rtcCommitGeometry(geom);
  uint32_t id = rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  throwIfEmbreeFailed();
  keepGeometry(id, data);
  return id;
}

void RayScene::keepGeometry(uint32_t id, const GeometryData& data) {
  if (impl_->geometries.size() <= id) impl_->geometries.resize(size_t(id) + 1);
  impl_->geometries[id] = data;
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
  GeometryData data;
  data.spheres = vb;
  keepGeometry(id, data);
  return id;
}

void* RayScene::embreeScene() const { return impl_->scene; }

RayHit RayScene::reported(RayHit hit) const {
  if (hit.status == RayHit::Status::Hit && hit.geometry < impl_->geometries.size())
    reportHit(impl_->geometries, hit);
  return hit;
}

void RayScene::commit(bool highQuality) {
  rtcSetSceneBuildQuality(impl_->scene,
                          highQuality ? RTC_BUILD_QUALITY_HIGH : RTC_BUILD_QUALITY_MEDIUM);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcCommitScene(impl_->scene);
  throwIfEmbreeFailed();
}

bool rayIsTraceable(const Vec3f& o, const Vec3f& d, float tMax) {
  // |x| <= limit for every component, NaN excluded: the bits of |x| order as the values do,
  // and a NaN's lie above infinity's. One branch-free maximum instead of six tests.
  auto magnitude = [](float x) { return std::bit_cast<uint32_t>(x) & 0x7fffffffu; };
  const uint32_t largest = std::max({magnitude(o.x), magnitude(o.y), magnitude(o.z), magnitude(d.x),
                                     magnitude(d.y), magnitude(d.z)});
  return largest <= std::bit_cast<uint32_t>(kEmbreeRayLimit) && tMax >= 0;  // (false for NaN)
}

bool RayScene::intersect(const Vec3f& o, const Vec3f& d, float tMax, RayHit& hit,
                         uint32_t mask) const {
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
  rh.ray.mask = mask;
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
  refineHit(impl_->geometries[hit.geometry], o, d, hit);
  if (anyHidden_) reportHit(impl_->geometries, hit);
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
  ray.mask = occlusionMask_;
  ray.id = 0;
  ray.flags = 0;
  rtcOccluded1(impl_->scene, &context, &ray);
  return ray.tfar < 0.0f;  // Embree sets tfar = -inf on a hit
}

namespace {

using embree::Packet;

// Fills the lanes of a packet from rays ids[0, n). Every lane gets a well-formed ray: lanes past
// n, and lanes whose ray Embree would reject, get an inactive one (tnear > tfar, valid[lane] =
// 0). Embree does not always honour `valid`: a packet wider than the native width (16 with
// its kernels capped at AVX2) goes through its stream filter, which ignores the mask and traces
// every lane whose tnear <= tfar, and asserts that such lanes are finite. Returns whether any
// lane is valid.
template <int W, typename RayK>
bool fillPacket(RayK& r, int* valid, const RayArrays& rays, const uint32_t* ids, int n,
                uint32_t commonMask) {
  bool any = false;
  for (int k = 0; k < W; ++k) {
    Vec3f o(0.0f), d(0.0f, 0.0f, 1.0f);
    float tNear = 1, tFar = 0;  // inactive
    valid[k] = 0;
    if (k < n) {
      const uint32_t i = ids[k];
      const Vec3f ro(rays.ox[i], rays.oy[i], rays.oz[i]), rd(rays.dx[i], rays.dy[i], rays.dz[i]);
      if (rayIsTraceable(ro, rd, rays.tMax[i])) {
        valid[k] = -1;
        any = true;
        o = ro, d = rd, tNear = 0, tFar = rays.tMax[i];
      }
    }
    r.org_x[k] = o.x;
    r.org_y[k] = o.y;
    r.org_z[k] = o.z;
    r.dir_x[k] = d.x;
    r.dir_y[k] = d.y;
    r.dir_z[k] = d.z;
    r.tnear[k] = tNear;
    r.tfar[k] = tFar;
    r.time[k] = 0.0f;
    r.mask[k] = k < n && rays.mask ? rays.mask[ids[k]] & commonMask : commonMask;
    r.id[k] = 0;
    r.flags[k] = 0;
  }
  return any;
}

// fillPacket<8> in AVX2: the rays' fields gathered eight at a time, rayIsTraceable's test on
// the lanes (the same comparisons of the components' magnitude bits), the inactive lanes' ray
// selected in. The same packet, in about a seventh of the instructions (the scalar loop took
// about 70 per ray: 5% of a lookdev render's).
__attribute__((target("avx2"))) bool fillPacket8Avx2(RTCRay8& r, int* valid, const RayArrays& rays,
                                                     const uint32_t* ids, int n,
                                                     uint32_t commonMask) {
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i inRange = _mm256_cmpgt_epi32(_mm256_set1_epi32(n), lane);
  __m256i id;
  if (n >= 8) {
    id = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(ids));
  } else {  // lanes past n read ray ids[0] (and stay inactive)
    alignas(32) uint32_t some[8];
    for (int k = 0; k < 8; ++k) some[k] = ids[k < n ? k : 0];
    id = _mm256_load_si256(reinterpret_cast<const __m256i*>(some));
  }
  const __m256 ox = _mm256_i32gather_ps(rays.ox, id, 4), oy = _mm256_i32gather_ps(rays.oy, id, 4),
               oz = _mm256_i32gather_ps(rays.oz, id, 4), dx = _mm256_i32gather_ps(rays.dx, id, 4),
               dy = _mm256_i32gather_ps(rays.dy, id, 4), dz = _mm256_i32gather_ps(rays.dz, id, 4),
               tMax = _mm256_i32gather_ps(rays.tMax, id, 4);
  // rayIsTraceable: the largest magnitude's bits at most the limit's (NaN's lie above), and a
  // tMax that is not negative or NaN. Magnitudes are below 2^31, so signed integer order holds.
  const __m256i absBits = _mm256_set1_epi32(0x7fffffff);
  const __m256i mx = _mm256_max_epi32(_mm256_castps_si256(ox) & absBits,
                                      _mm256_castps_si256(oy) & absBits),
                my = _mm256_max_epi32(_mm256_castps_si256(oz) & absBits,
                                      _mm256_castps_si256(dx) & absBits),
                mz = _mm256_max_epi32(_mm256_castps_si256(dy) & absBits,
                                      _mm256_castps_si256(dz) & absBits);
  const __m256i largest = _mm256_max_epi32(_mm256_max_epi32(mx, my), mz);
  const __m256i limit = _mm256_set1_epi32(int32_t(std::bit_cast<uint32_t>(kEmbreeRayLimit)));
  const __m256 traceable = _mm256_and_ps(
      _mm256_castsi256_ps(_mm256_andnot_si256(_mm256_cmpgt_epi32(largest, limit), inRange)),
      _mm256_cmp_ps(tMax, _mm256_setzero_ps(), _CMP_GE_OQ));
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  _mm256_store_ps(r.org_x, _mm256_and_ps(ox, traceable));
  _mm256_store_ps(r.org_y, _mm256_and_ps(oy, traceable));
  _mm256_store_ps(r.org_z, _mm256_and_ps(oz, traceable));
  _mm256_store_ps(r.dir_x, _mm256_and_ps(dx, traceable));
  _mm256_store_ps(r.dir_y, _mm256_and_ps(dy, traceable));
  _mm256_store_ps(r.dir_z, _mm256_blendv_ps(one, dz, traceable));
  _mm256_store_ps(r.tnear, _mm256_blendv_ps(one, zero, traceable));
  _mm256_store_ps(r.tfar, _mm256_and_ps(tMax, traceable));
  _mm256_store_ps(r.time, zero);
  __m256i mask = _mm256_set1_epi32(int32_t(commonMask));
  if (rays.mask)
    mask = _mm256_blendv_epi8(
        mask,
        _mm256_and_si256(mask,
                         _mm256_i32gather_epi32(reinterpret_cast<const int*>(rays.mask), id, 4)),
        inRange);
  _mm256_store_si256(reinterpret_cast<__m256i*>(r.mask), mask);
  _mm256_store_si256(reinterpret_cast<__m256i*>(r.id), _mm256_setzero_si256());
  _mm256_store_si256(reinterpret_cast<__m256i*>(r.flags), _mm256_setzero_si256());
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(valid), _mm256_castps_si256(traceable));
  return _mm256_movemask_ps(traceable) != 0;
}

// The packet fill for width W: fillPacket8Avx2 where the CPU has AVX2.
template <int W, typename RayK>
bool fillRays(RayK& r, int* valid, const RayArrays& rays, const uint32_t* ids, int n,
              uint32_t commonMask) {
  if constexpr (W == 8)
    if (simd::kernelsUseAvx2()) return fillPacket8Avx2(r, valid, rays, ids, n, commonMask);
  return fillPacket<W>(r, valid, rays, ids, n, commonMask);
}

// Lane k of a packet's results as a RayHit, with Embree's t, u and v (which the refinement
// replaces). Returns whether it is a hit.
template <typename RayHitK>
bool takeHit(RayHit& hit, const RayHitK& rh, const int* valid, int k) {
  if (!valid[k]) {
    hit.status = RayHit::Status::Untraceable;
    return false;
  }
  if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) {
    hit.status = RayHit::Status::Miss;
    return false;
  }
  hit.status = RayHit::Status::Hit;
  hit.t = rh.ray.tfar[k];
  hit.geometry = rh.hit.geomID[k];
  hit.primitive = rh.hit.primID[k];
  hit.u = rh.hit.u[k];
  hit.v = rh.hit.v[k];
  return true;
}

// The corners of triangles primitive[0, 8) of `g` into lanes lane-(lane + 7) of `h`.
__attribute__((target("avx2"))) void loadCorners8Avx2(TriangleHits& h, const GeometryData& g,
                                                      const uint32_t* primitive, int lane) {
  float* const corners[3][3] = {{h.p0x + lane, h.p0y + lane, h.p0z + lane},
                                {h.p1x + lane, h.p1y + lane, h.p1z + lane},
                                {h.p2x + lane, h.p2y + lane, h.p2z + lane}};
  loadTriangleCorners8(g.indices, g.positions, primitive + lane, corners);
}

// The refinement of an 8- or 16-ray packet's triangle hits all on geometry `g` (the common
// case), lane for lane: the rays are the packet's own lanes, the corners loaded eight at a time
// (core/triangle_corners.h; Embree's and the shared vertex buffers have a spare element), lanes
// without a hit repeat one with a hit. Writes each hit as intersectPackets' general loop
// would; returns false, doing nothing, for packets with hits on several geometries or on
// spheres (the general loop takes those).
template <int W, typename RayHitW>
bool refinePacket(const RayHitW& rh, const int* valid, const std::vector<GeometryData>& geometries,
                  RayHit* const* hitOf, int n) {
  static_assert(W % 8 == 0 && W <= kRefineLanes);
  int first = -1;
  for (int k = 0; k < n; ++k) {
    if (!valid[k] || rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) continue;
    if (first < 0) first = k;
    if (rh.hit.geomID[k] != rh.hit.geomID[first]) return false;
  }
  alignas(64) TriangleHits tri;
  const GeometryData* hidden = nullptr;  // the packet's hits are on a mesh's hidden triangles
  if (first >= 0) {
    const GeometryData& g = geometries[rh.hit.geomID[first]];
    if (!g.indices) return false;
    if (g.reports) hidden = &g;
    alignas(32) uint32_t primitive[W];
    for (int k = 0; k < W; ++k) {
      const bool hit = k < n && valid[k] && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
      primitive[k] = rh.hit.primID[hit ? k : first];
    }
    std::memcpy(tri.ox, rh.ray.org_x, sizeof rh.ray.org_x);
    std::memcpy(tri.oy, rh.ray.org_y, sizeof rh.ray.org_y);
    std::memcpy(tri.oz, rh.ray.org_z, sizeof rh.ray.org_z);
    std::memcpy(tri.dx, rh.ray.dir_x, sizeof rh.ray.dir_x);
    std::memcpy(tri.dy, rh.ray.dir_y, sizeof rh.ray.dir_y);
    std::memcpy(tri.dz, rh.ray.dir_z, sizeof rh.ray.dir_z);
    for (int lane = 0; lane < W; lane += 8) loadCorners8Avx2(tri, g, primitive, lane);
    refineTriangleHits(tri, W);
  }
  for (int k = 0; k < n; ++k) {
    RayHit& hit = *hitOf[k];
    if (!takeHit(hit, rh, valid, k)) continue;
    if (tri.ok[k]) hit.t = tri.t[k], hit.u = tri.u[k], hit.v = tri.v[k];
    if (hidden)
      hit.primitive = hidden->meshPrimitive(hit.primitive), hit.geometry = hidden->reportAs;
  }
  return true;
}

template <int W>
void intersectPackets(RTCScene scene, const std::vector<GeometryData>& geometries,
                      const RayArrays& rays, const uint32_t* ids, int count, RayHit* hits,
                      bool coherent, bool anyHidden) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags =
      coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  alignas(64) typename Packet<W>::RayHit rh;
  alignas(64) int valid[W];
  for (int start = 0; start < count; start += W) {
    const int n = std::min(W, count - start);
    const uint32_t* chunk = ids + start;
    if (fillRays<W>(rh.ray, valid, rays, chunk, n, kRaySeesEverything)) {
      for (int k = 0; k < W; ++k) {
        rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      }
      Packet<W>::intersect(valid, scene, &context, &rh);
    }
    if constexpr (W == 8 || W == 16) {
      if (simd::kernelsUseAvx2()) {
        RayHit* hitOf[W];
        for (int k = 0; k < n; ++k) hitOf[k] = &hits[chunk[k]];
        if (refinePacket<W>(rh, valid, geometries, hitOf, n)) continue;
      }
    }
    // The triangle hits' t, u and v, recomputed together.
    static_assert(W <= kRefineLanes);
    TriangleHits tri;
    RayHit* refined[W];
    int m = 0;
    for (int k = 0; k < n; ++k) {
      RayHit& hit = hits[chunk[k]];
      if (takeHit(hit, rh, valid, k)) {
        const Vec3f o(rh.ray.org_x[k], rh.ray.org_y[k], rh.ray.org_z[k]),
            d(rh.ray.dir_x[k], rh.ray.dir_y[k], rh.ray.dir_z[k]);
        const GeometryData& g = geometries[hit.geometry];
        if (g.indices) {
          gatherTriangle(tri, m, g, hit.primitive, o, d);
          refined[m++] = &hit;
        } else {
          refineHit(g, o, d, hit);
        }
      }
    }
    refineTriangleHits(tri, m);
    for (int j = 0; j < m; ++j)
      if (tri.ok[j]) refined[j]->t = tri.t[j], refined[j]->u = tri.u[j], refined[j]->v = tri.v[j];
    if (anyHidden)
      for (int j = 0; j < m; ++j) reportHit(geometries, *refined[j]);
  }
}

template <int W>
void occludedPackets(RTCScene scene, const RayArrays& rays, const uint32_t* ids, int count,
                     uint8_t* blocked, uint32_t mask) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  alignas(64) typename Packet<W>::Ray r;
  alignas(64) int valid[W];
  for (int start = 0; start < count; start += W) {
    const int n = std::min(W, count - start);
    const uint32_t* chunk = ids + start;
    if (fillRays<W>(r, valid, rays, chunk, n, mask))
      Packet<W>::occluded(valid, scene, &context, &r);
    // Embree sets tfar = -inf on a hit; an untraceable ray carries no light, so it counts as
    // blocked.
    for (int k = 0; k < n; ++k) blocked[chunk[k]] = !valid[k] || r.tfar[k] < 0.0f;
  }
}

}  // namespace

void RayScene::setPacketWidth(int width) {
  if (width != 1 && width != 4 && width != 8 && width != 16)
    throw std::invalid_argument("packet width must be 1, 4, 8 or 16");
  packetWidth_ = width;
}

void RayScene::intersect(const RayArrays& rays, const uint32_t* ids, int count, RayHit* hits,
                         bool coherent) const {
  const std::vector<GeometryData>& g = impl_->geometries;
  if (packetWidth_ == 1) {
    for (int k = 0; k < count; ++k) {
      const uint32_t i = ids[k];
      const Vec3f o(rays.ox[i], rays.oy[i], rays.oz[i]), d(rays.dx[i], rays.dy[i], rays.dz[i]);
      RayHit& hit = hits[i];
      if (!rayIsTraceable(o, d, rays.tMax[i]))
        hit.status = RayHit::Status::Untraceable;
      else if (!intersect(o, d, rays.tMax[i], hit, rays.mask ? rays.mask[i] : kRaySeesEverything))
        hit.status = RayHit::Status::Miss;
    }
  } else if (packetWidth_ == 4) {
    intersectPackets<4>(impl_->scene, g, rays, ids, count, hits, coherent, anyHidden_);
  } else if (packetWidth_ == 8) {
    intersectPackets<8>(impl_->scene, g, rays, ids, count, hits, coherent, anyHidden_);
  } else {
    intersectPackets<16>(impl_->scene, g, rays, ids, count, hits, coherent, anyHidden_);
  }
  if (RayRecorder* r = RayRecorder::active()) r->recordIntersect(rays, ids, count, hits, coherent);
}

void RayScene::occluded(const RayArrays& rayArrays, const uint32_t* ids, int count,
                        uint8_t* blocked) const {
  RayArrays rays = rayArrays;
  rays.mask = nullptr;  // (occlusion rays all take occlusionMask_)
  if (packetWidth_ == 1) {
    for (int k = 0; k < count; ++k) {
      const uint32_t i = ids[k];
      const Vec3f o(rays.ox[i], rays.oy[i], rays.oz[i]), d(rays.dx[i], rays.dy[i], rays.dz[i]);
      blocked[i] = !rayIsTraceable(o, d, rays.tMax[i]) || occluded(o, d, rays.tMax[i]);
    }
  } else if (packetWidth_ == 4) {
    occludedPackets<4>(impl_->scene, rays, ids, count, blocked, occlusionMask_);
  } else if (packetWidth_ == 8) {
    occludedPackets<8>(impl_->scene, rays, ids, count, blocked, occlusionMask_);
  } else {
    occludedPackets<16>(impl_->scene, rays, ids, count, blocked, occlusionMask_);
  }
  if (RayRecorder* rec = RayRecorder::active())
    rec->recordOccluded(rays, ids, count, blocked, occlusionMask_);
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
