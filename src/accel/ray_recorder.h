// Recording of the rays given to RayScene's batched queries, for replay through bare Embree
// (bench/ray_replay.cpp). Set ILLUM_RECORD_RAYS=FILE to record a whole run (the file is written
// when the process exits), or use RayRecorder::start()/stop() in-process.
//
// File format (little-endian), version 2:
//   header   char magic[8] = "ILLUMRAY"; uint32 version; uint32 recordBytes (= 44);
//            uint64 rayCount; uint64 batchCount
//   batches  uint32 flags (kBatchOcclusion | kBatchCoherent); uint32 count; then `count` records
//   record   float origin[3], direction[3], tMax, hitT; uint32 geometry, primitive, mask
// Intersections record their result: geometry = the hit's id, kNoHit or kUntraceable, with the
// primitive and t of a hit. Occlusion queries record whether the ray was blocked in `geometry`
// (1 or 0). A batch is one call of a batched query, so the replay reproduces the packets.
// Batches of one thread are in the file in call order; threads interleave in large chunks.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "accel/ray_scene.h"

namespace illum {

inline constexpr uint32_t kRayFileVersion = 2;  // 2: the ray's mask (accel/ray_scene.h)
inline constexpr uint32_t kBatchOcclusion = 1u;
inline constexpr uint32_t kBatchCoherent = 2u;
inline constexpr uint32_t kNoHit = 0xffffffffu;
inline constexpr uint32_t kUntraceable = 0xfffffffeu;

class RayRecorder;
namespace detail {
inline std::atomic<RayRecorder*> activeRayRecorder{nullptr};
}

class RayRecorder {
 public:
  // The recorder in use, or null: one relaxed load, so an unrecorded batch costs one
  // predictable branch.
  static RayRecorder* active() { return detail::activeRayRecorder.load(std::memory_order_relaxed); }
  // Starts recording to `path` (stopping any recording in progress first). Each thread's
  // batches are buffered and written in chunks of about `flushBytes`. The file is created by
  // the first write.
  static void start(const std::filesystem::path& path, size_t flushBytes = size_t(8) << 20);
  // Writes out every thread's buffer and the final header and closes the file. Call only when
  // no ray query is running. Returns the number of rays written (0 when nothing was recording).
  static uint64_t stop();

  void recordIntersect(const RayArrays& rays, const uint32_t* ids, int count, const RayHit* hits,
                       bool coherent);
  // `mask`: the occlusion mask the rays were traced with (RayScene::occlusionMask).
  void recordOccluded(const RayArrays& rays, const uint32_t* ids, int count, const uint8_t* blocked,
                      uint32_t mask = kRaySeesEverything);

  ~RayRecorder();

 private:
  struct ThreadBuffer;
  struct Impl;
  explicit RayRecorder(std::unique_ptr<Impl> impl);
  ThreadBuffer& localBuffer();
  std::unique_ptr<Impl> impl_;
};

// A ray file read back, rays in structure-of-arrays form in file order.
struct RecordedRays {
  struct Batch {
    uint64_t first = 0;  // index of its first ray
    uint32_t count = 0;
    uint32_t flags = 0;  // kBatchOcclusion, kBatchCoherent
  };
  std::vector<Batch> batches;
  std::vector<float> ox, oy, oz, dx, dy, dz, tMax;
  std::vector<float> hitT;                    // intersections that hit
  std::vector<uint32_t> geometry, primitive;  // see the file format above
  std::vector<uint32_t> mask;                 // each ray's (accel/ray_scene.h)

  size_t size() const { return ox.size(); }
  // Rays from index `first` on (ray ids of a batch are then 0 ... count - 1).
  RayArrays arrays(uint64_t first = 0) {
    return {ox.data() + first, oy.data() + first, oz.data() + first,   dx.data() + first,
            dy.data() + first, dz.data() + first, tMax.data() + first, mask.data() + first};
  }
};

// Throws std::runtime_error naming the file on a read error or a malformed file.
RecordedRays readRecordedRays(const std::filesystem::path& path);

}  // namespace illum
