// Replays a ray file recorded with ILLUM_RECORD_RAYS (src/accel/ray_recorder.h) through the
// scene's Embree BVH on all threads, three ways: bare Embree one ray at a time, bare Embree in
// the recorded packets of 16, and illum's RayScene batched queries (what the path tracer calls).
// The scene is loaded and built as `illum render` does, so the BVH is the one the rays came from.
// Usage: illum_ray_replay SCENE RAYS.bin [repeats]
#include <embree3/rtcore.h>
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <iterator>
#include <numeric>
#include <vector>

#include "accel/embree_packet.h"
#include "accel/ray_recorder.h"
#include "app/scene_setup.h"
#include "bench_timing.h"

using namespace illum;
using bench::median;
using bench::now;

namespace {

using embree::Packet;

struct Replay {
  RTCScene scene;
  const RayScene* rayScene;
  RecordedRays& rec;
  std::vector<uint8_t> traceable;  // rayIsTraceable, decided once before timing
  std::vector<uint32_t> iota;      // ray ids 0 ... largest batch
  std::vector<RayHit> hits;        // results of the last replay
  std::vector<uint8_t> blocked;

  void single(const RecordedRays::Batch& b) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (uint64_t i = b.first; i < b.first + b.count; ++i) {
      if (!traceable[i]) {
        hits[i].status = RayHit::Status::Untraceable;
        blocked[i] = 1;
        continue;
      }
      RTCRayHit rh;
      rh.ray.org_x = rec.ox[i], rh.ray.org_y = rec.oy[i], rh.ray.org_z = rec.oz[i];
      rh.ray.dir_x = rec.dx[i], rh.ray.dir_y = rec.dy[i], rh.ray.dir_z = rec.dz[i];
      rh.ray.tnear = 0.0f;
      rh.ray.tfar = rec.tMax[i];
      rh.ray.time = 0.0f;
      rh.ray.mask = rec.mask[i];
      rh.ray.id = 0;
      rh.ray.flags = 0;
      if (b.flags & kBatchOcclusion) {
        rtcOccluded1(scene, &context, &rh.ray);
        blocked[i] = rh.ray.tfar < 0.0f;
        continue;
      }
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &context, &rh);
      storeHit(hits[i], rh.hit.geomID, rh.hit.primID, rh.ray.tfar, rh.hit.u, rh.hit.v);
    }
  }

  template <int kPacket>
  void packets(const RecordedRays::Batch& b) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = (b.flags & kBatchCoherent) ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT
                                               : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    alignas(64) typename Packet<kPacket>::RayHit rh;
    alignas(64) int valid[kPacket];
    for (uint64_t start = b.first; start < b.first + b.count; start += kPacket) {
      const int n = int(std::min<uint64_t>(kPacket, b.first + b.count - start));
      for (int k = 0; k < kPacket; ++k) {
        const uint64_t i = start + uint64_t(k);
        valid[k] = k < n && traceable[i] ? -1 : 0;
        if (!valid[k]) {
          // Inactive (tnear > tfar): Embree's stream filter, which packets wider than the
          // CPU's native width go through, ignores `valid` (src/accel/ray_scene.cpp).
          rh.ray.org_x[k] = rh.ray.org_y[k] = rh.ray.org_z[k] = 0.0f;
          rh.ray.dir_x[k] = rh.ray.dir_y[k] = 0.0f, rh.ray.dir_z[k] = 1.0f;
          rh.ray.tnear[k] = 1.0f, rh.ray.tfar[k] = 0.0f, rh.ray.time[k] = 0.0f;
          rh.ray.mask[k] = 0xffffffffu, rh.ray.id[k] = 0, rh.ray.flags[k] = 0;
          continue;
        }
        rh.ray.org_x[k] = rec.ox[i], rh.ray.org_y[k] = rec.oy[i], rh.ray.org_z[k] = rec.oz[i];
        rh.ray.dir_x[k] = rec.dx[i], rh.ray.dir_y[k] = rec.dy[i], rh.ray.dir_z[k] = rec.dz[i];
        rh.ray.tnear[k] = 0.0f;
        rh.ray.tfar[k] = rec.tMax[i];
        rh.ray.time[k] = 0.0f;
        rh.ray.mask[k] = rec.mask[i];
        rh.ray.id[k] = 0;
        rh.ray.flags[k] = 0;
        rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      }
      if (b.flags & kBatchOcclusion) {
        Packet<kPacket>::occluded(valid, scene, &context, &rh.ray);
        for (int k = 0; k < n; ++k) blocked[start + uint64_t(k)] = !valid[k] || rh.ray.tfar[k] < 0;
        continue;
      }
      Packet<kPacket>::intersect(valid, scene, &context, &rh);
      for (int k = 0; k < n; ++k) {
        RayHit& h = hits[start + uint64_t(k)];
        if (!valid[k])
          h.status = RayHit::Status::Untraceable;
        else
          storeHit(h, rh.hit.geomID[k], rh.hit.primID[k], rh.ray.tfar[k], rh.hit.u[k], rh.hit.v[k]);
      }
    }
  }

  void rayScenePackets(const RecordedRays::Batch& b) {
    const RayArrays rays = rec.arrays(b.first);
    if (b.flags & kBatchOcclusion)
      rayScene->occluded(rays, iota.data(), int(b.count), blocked.data() + b.first);
    else
      rayScene->intersect(rays, iota.data(), int(b.count), hits.data() + b.first,
                          (b.flags & kBatchCoherent) != 0);
  }

  // RayScene's queries on the batch's rays ordered by direction octant (a counting sort whose
  // cost is timed with the queries).
  void raySceneOctants(const RecordedRays::Batch& b) {
    const RayArrays rays = rec.arrays(b.first);
    thread_local std::vector<uint32_t> ids;
    ids.resize(b.count);
    uint32_t start[9] = {};
    auto octant = [&](uint32_t i) {
      return uint32_t(std::signbit(rays.dx[i])) | uint32_t(std::signbit(rays.dy[i])) << 1 |
             uint32_t(std::signbit(rays.dz[i])) << 2;
    };
    for (uint32_t i = 0; i < b.count; ++i) ++start[octant(i) + 1];
    for (int k = 1; k < 9; ++k) start[k] += start[k - 1];
    for (uint32_t i = 0; i < b.count; ++i) ids[start[octant(i)]++] = i;
    if (b.flags & kBatchOcclusion)
      rayScene->occluded(rays, ids.data(), int(b.count), blocked.data() + b.first);
    else
      rayScene->intersect(rays, ids.data(), int(b.count), hits.data() + b.first,
                          (b.flags & kBatchCoherent) != 0);
  }

  static void storeHit(RayHit& h, uint32_t geometry, uint32_t primitive, float t, float u,
                       float v) {
    if (geometry == RTC_INVALID_GEOMETRY_ID) {
      h.status = RayHit::Status::Miss;
      return;
    }
    h.status = RayHit::Status::Hit;
    h.geometry = geometry;
    h.primitive = primitive;
    h.t = t;
    h.u = u;
    h.v = v;
  }

  // Rays whose result differs from the recorded one: intersections whose hit differs in
  // geometry or primitive, of which those whose t differs too; occlusion queries.
  struct Mismatches {
    uint64_t hits = 0, hitsT = 0, occlusion = 0;
  };
  Mismatches mismatches() const {
    Mismatches bad;
    for (const RecordedRays::Batch& b : rec.batches)
      for (uint64_t i = b.first; i < b.first + b.count; ++i) {
        if (b.flags & kBatchOcclusion) {
          bad.occlusion += blocked[i] != rec.geometry[i];
          continue;
        }
        // (Bare Embree's hits on a mesh's hidden triangles, as RayScene reports them.)
        const RayHit h = rayScene->reported(hits[i]);
        const uint32_t g = h.status == RayHit::Status::Hit    ? h.geometry
                           : h.status == RayHit::Status::Miss ? kNoHit
                                                              : kUntraceable;
        if (g != rec.geometry[i] || (g < kUntraceable && h.primitive != rec.primitive[i])) {
          ++bad.hits;
          bad.hitsT += g != rec.geometry[i] || g >= kUntraceable || h.t != rec.hitT[i];
        }
      }
    return bad;
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    fmt::print(stderr, "usage: {} SCENE RAYS.bin [repeats]\n", argv[0]);
    return 1;
  }
  const int repeats = argc > 3 ? std::max(1, std::atoi(argv[3])) : 5;
  RayRecorder::stop();  // never record the replay (ILLUM_RECORD_RAYS left set)
  try {
    PreparedScene prepared;
    Diagnostics diagnostics;
    prepared.description = loadSceneDescription(argv[1], {});
    // (A [lookdev] scene file is the lookdev stage, built as `illum render` builds it.)
    if (prepared.description.lookdev.given) {
      loadLookdevScene(prepared, {}, diagnostics);
    } else {
      loadPreparedScene(prepared, {}, diagnostics);
      buildRender(prepared, diagnostics);
    }
    const RayScene& rayScene = prepared.render().rays;

    double t0 = now();
    RecordedRays rec = readRecordedRays(argv[2]);
    const double readSeconds = now() - t0;
    const uint64_t n = rec.size();
    if (n == 0) throw std::runtime_error("the ray file holds no rays");

    Replay replay{static_cast<RTCScene>(rayScene.embreeScene()), &rayScene, rec, {}, {}, {}, {}};
    replay.traceable.resize(n);
    for (uint64_t i = 0; i < n; ++i)
      replay.traceable[i] = rayIsTraceable({rec.ox[i], rec.oy[i], rec.oz[i]},
                                           {rec.dx[i], rec.dy[i], rec.dz[i]}, rec.tMax[i]);
    uint64_t camera = 0, bounce = 0, shadow = 0, shadowBatches = 0, maxBatch = 0;
    for (const RecordedRays::Batch& b : rec.batches) {
      maxBatch = std::max<uint64_t>(maxBatch, b.count);
      if (b.flags & kBatchOcclusion)
        shadow += b.count, ++shadowBatches;
      else if (b.flags & kBatchCoherent)
        camera += b.count;
      else
        bounce += b.count;
    }
    replay.iota.resize(maxBatch);
    std::iota(replay.iota.begin(), replay.iota.end(), 0u);
    replay.hits.resize(n);
    replay.blocked.resize(n);

    const int threads = tbb::info::default_concurrency();
    fmt::print("scene {}: {} triangles; {} threads\n", argv[1],
               prepared.renderMesh().triangleCount(), threads);
    fmt::print("rays {} in {} batches (read {:.2f} s), mean batch {:.0f} rays\n", n,
               rec.batches.size(), readSeconds, double(n) / double(rec.batches.size()));
    auto pct = [&](uint64_t k) { return 100.0 * double(k) / double(n); };
    fmt::print(
        "mix: intersect camera {} ({:.1f}%), intersect bounce {} ({:.1f}%), occlusion {} "
        "({:.1f}%, mean batch {:.0f})\n",
        camera, pct(camera), bounce, pct(bounce), shadow, pct(shadow),
        shadowBatches ? double(shadow) / double(shadowBatches) : 0.0);

    struct Mode {
      const char* name;
      const char* what;
      void (Replay::*run)(const RecordedRays::Batch&);
    };
    const Mode modes[] = {
        {"single", "rtcIntersect1/rtcOccluded1 per ray", &Replay::single},
        {"packet8", "rtcIntersect8/rtcOccluded8, recorded rays in eights", &Replay::packets<8>},
        {"packet16", "rtcIntersect16/rtcOccluded16, recorded packets", &Replay::packets<16>},
        {"rayscene", "RayScene batched queries, as the path tracer calls them",
         &Replay::rayScenePackets},
        {"octants", "RayScene batched queries, each batch sorted by direction octant",
         &Replay::raySceneOctants},
    };
    // Each mode's results are checked after its warm-up run; the timed runs go round the modes,
    // so that a change in the machine's load affects them alike.
    auto run = [&](const Mode& mode) {
      const double start = now();
      tbb::parallel_for(tbb::blocked_range<size_t>(0, rec.batches.size(), 4),
                        [&](const tbb::blocked_range<size_t>& range) {
                          for (size_t b = range.begin(); b != range.end(); ++b)
                            (replay.*mode.run)(rec.batches[b]);
                        });
      return now() - start;
    };
    constexpr int kModes = int(std::size(modes));
    Replay::Mismatches bad[kModes];
    for (int m = 0; m < kModes; ++m) {
      run(modes[m]);
      bad[m] = replay.mismatches();
    }
    std::vector<double> seconds[kModes];
    for (int r = 0; r < repeats; ++r)
      for (int m = 0; m < kModes; ++m) seconds[m].push_back(run(modes[m]));
    for (int m = 0; m < kModes; ++m) {
      const double s = median(seconds[m]);
      fmt::print(
          "mode {:<9} {:8.2f} Mrays/s  {:.3f} s median of {}  ({}); differs from the recording: "
          "{} hits ({} with another t), {} occlusion results\n",
          modes[m].name, double(n) / s * 1e-6, s, repeats, modes[m].what, bad[m].hits, bad[m].hitsT,
          bad[m].occlusion);
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "illum_ray_replay: {}\n", e.what());
    return 2;
  }
  return 0;
}
