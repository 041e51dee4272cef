#include "accel/ray_recorder.h"

#include <bit>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <mutex>
#include <stdexcept>
#include <string>

namespace illum {

static_assert(std::endian::native == std::endian::little, "ray files are little-endian");

namespace {

constexpr char kMagic[8] = {'I', 'L', 'L', 'U', 'M', 'R', 'A', 'Y'};
constexpr size_t kHeaderBytes = 32;

struct Record {
  float o[3], d[3], tMax, hitT;
  uint32_t geometry, primitive, mask;
};
static_assert(sizeof(Record) == 44);

struct BatchHeader {
  uint32_t flags, count;
};
static_assert(sizeof(BatchHeader) == 8);

void encodeHeader(unsigned char* out, uint64_t rays, uint64_t batches) {
  const uint32_t version = kRayFileVersion, recordBytes = sizeof(Record);
  std::memcpy(out, kMagic, 8);
  std::memcpy(out + 8, &version, 4);
  std::memcpy(out + 12, &recordBytes, 4);
  std::memcpy(out + 16, &rays, 8);
  std::memcpy(out + 24, &batches, 8);
}

std::atomic<uint64_t> nextRecorderId{1};

}  // namespace

struct RayRecorder::ThreadBuffer {
  std::mutex mutex;  // uncontended but for stop()
  std::vector<unsigned char> data;
  uint64_t rays = 0, batches = 0;
};

struct RayRecorder::Impl {
  std::filesystem::path path;
  size_t flushBytes = 0;
  uint64_t id = 0;
  std::mutex registryMutex;
  std::vector<std::unique_ptr<ThreadBuffer>> buffers;
  std::mutex fileMutex;
  std::FILE* file = nullptr;
  bool failed = false;
  uint64_t rays = 0, batches = 0;

  void fail(const std::string& what) {
    if (!failed)
      std::cerr << "illum: warning: ray recording to " << path.string() << " failed: " << what
                << '\n';
    failed = true;
  }

  // Appends the buffer's batches to the file and empties it (the caller holds b.mutex).
  void flush(ThreadBuffer& b) {
    if (b.data.empty()) return;
    std::lock_guard lock(fileMutex);
    if (!file && !failed) {
      file = std::fopen(path.string().c_str(), "wb");
      unsigned char header[kHeaderBytes];
      encodeHeader(header, 0, 0);
      if (!file || std::fwrite(header, 1, kHeaderBytes, file) != kHeaderBytes)
        fail("cannot create the file");
    }
    if (!failed && std::fwrite(b.data.data(), 1, b.data.size(), file) != b.data.size())
      fail("write error");
    if (!failed) {
      rays += b.rays;
      batches += b.batches;
    }
    b.data.clear();
    b.rays = b.batches = 0;
  }
};

namespace {
struct ThreadCache {
  uint64_t recorder = 0;
  void* buffer = nullptr;
};
thread_local ThreadCache threadCache;
}  // namespace

RayRecorder::RayRecorder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RayRecorder::~RayRecorder() = default;

void RayRecorder::start(const std::filesystem::path& path, size_t flushBytes) {
  stop();
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->flushBytes = flushBytes;
  impl->id = nextRecorderId.fetch_add(1);
  detail::activeRayRecorder.store(new RayRecorder(std::move(impl)), std::memory_order_release);
}

uint64_t RayRecorder::stop() {
  RayRecorder* r = detail::activeRayRecorder.exchange(nullptr);
  if (!r) return 0;
  Impl& m = *r->impl_;
  {
    std::lock_guard registry(m.registryMutex);
    for (auto& b : m.buffers) {
      std::lock_guard lock(b->mutex);
      m.flush(*b);
    }
  }
  uint64_t rays = 0;
  if (m.file) {
    unsigned char header[kHeaderBytes];
    encodeHeader(header, m.rays, m.batches);
    if (!m.failed && (std::fseek(m.file, 0, SEEK_SET) != 0 ||
                      std::fwrite(header, 1, kHeaderBytes, m.file) != kHeaderBytes))
      m.fail("write error");
    if (std::fclose(m.file) != 0) m.fail("write error");
    m.file = nullptr;
    if (!m.failed) rays = m.rays;
  }
  delete r;
  return rays;
}

RayRecorder::ThreadBuffer& RayRecorder::localBuffer() {
  ThreadCache& c = threadCache;
  if (c.recorder != impl_->id) {
    auto b = std::make_unique<ThreadBuffer>();
    b->data.reserve(impl_->flushBytes + 4096);
    c.buffer = b.get();
    c.recorder = impl_->id;
    std::lock_guard registry(impl_->registryMutex);
    impl_->buffers.push_back(std::move(b));
  }
  return *static_cast<ThreadBuffer*>(c.buffer);
}

namespace {
// Appends one batch; `result(id, record)` fills the result fields.
template <typename Result>
void appendBatch(std::vector<unsigned char>& data, const RayArrays& rays, const uint32_t* ids,
                 int count, uint32_t flags, uint32_t commonMask, Result result) {
  const BatchHeader h{flags, uint32_t(count)};
  const size_t at = data.size();
  data.resize(at + sizeof h + size_t(count) * sizeof(Record));
  std::memcpy(data.data() + at, &h, sizeof h);
  unsigned char* out = data.data() + at + sizeof h;
  for (int k = 0; k < count; ++k, out += sizeof(Record)) {
    const uint32_t i = ids[k];
    Record r{{rays.ox[i], rays.oy[i], rays.oz[i]},
             {rays.dx[i], rays.dy[i], rays.dz[i]},
             rays.tMax[i],
             0.0f,
             0,
             0,
             (rays.mask ? rays.mask[i] : kRaySeesEverything) & commonMask};
    result(i, r);
    std::memcpy(out, &r, sizeof r);
  }
}
}  // namespace

void RayRecorder::recordIntersect(const RayArrays& rays, const uint32_t* ids, int count,
                                  const RayHit* hits, bool coherent) {
  if (count <= 0) return;
  ThreadBuffer& b = localBuffer();
  std::lock_guard lock(b.mutex);
  appendBatch(b.data, rays, ids, count, coherent ? kBatchCoherent : 0u, kRaySeesEverything,
              [&](uint32_t i, Record& r) {
                const RayHit& h = hits[i];
                if (h.status == RayHit::Status::Hit) {
                  r.hitT = h.t;
                  r.geometry = h.geometry;
                  r.primitive = h.primitive;
                } else {
                  r.geometry = h.status == RayHit::Status::Miss ? kNoHit : kUntraceable;
                }
              });
  b.rays += uint64_t(count);
  ++b.batches;
  if (b.data.size() >= impl_->flushBytes) impl_->flush(b);
}

void RayRecorder::recordOccluded(const RayArrays& rays, const uint32_t* ids, int count,
                                 const uint8_t* blocked, uint32_t mask) {
  if (count <= 0) return;
  ThreadBuffer& b = localBuffer();
  std::lock_guard lock(b.mutex);
  appendBatch(b.data, rays, ids, count, kBatchOcclusion, mask,
              [&](uint32_t i, Record& r) { r.geometry = blocked[i] ? 1u : 0u; });
  b.rays += uint64_t(count);
  ++b.batches;
  if (b.data.size() >= impl_->flushBytes) impl_->flush(b);
}

namespace {
// ILLUM_RECORD_RAYS: record the whole run, written out when the process exits.
struct EnvironmentRecording {
  EnvironmentRecording() {
    const char* path = std::getenv("ILLUM_RECORD_RAYS");
    if (path && *path) RayRecorder::start(path);
  }
  ~EnvironmentRecording() {
    const char* path = std::getenv("ILLUM_RECORD_RAYS");
    if (RayRecorder::active()) {
      const uint64_t rays = RayRecorder::stop();
      if (rays && path) std::cerr << "illum: recorded " << rays << " rays to " << path << '\n';
    }
  }
} environmentRecording;
}  // namespace

RecordedRays readRecordedRays(const std::filesystem::path& path) {
  const std::string name = path.string();
  auto error = [&](const std::string& what) {
    return std::runtime_error("ray file " + name + ": " + what);
  };
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(name.c_str(), "rb"), std::fclose);
  if (!f) throw error("cannot open");
  unsigned char header[kHeaderBytes];
  if (std::fread(header, 1, kHeaderBytes, f.get()) != kHeaderBytes) throw error("truncated header");
  if (std::memcmp(header, kMagic, 8) != 0) throw error("not a ray file");
  uint32_t version, recordBytes;
  uint64_t rayCount, batchCount;
  std::memcpy(&version, header + 8, 4);
  std::memcpy(&recordBytes, header + 12, 4);
  std::memcpy(&rayCount, header + 16, 8);
  std::memcpy(&batchCount, header + 24, 8);
  if (version != kRayFileVersion || recordBytes != sizeof(Record))
    throw error("unsupported version " + std::to_string(version));

  RecordedRays out;
  for (auto* v : {&out.ox, &out.oy, &out.oz, &out.dx, &out.dy, &out.dz, &out.tMax, &out.hitT})
    v->resize(rayCount);
  out.geometry.resize(rayCount);
  out.primitive.resize(rayCount);
  out.mask.resize(rayCount);
  out.batches.reserve(batchCount);
  std::vector<Record> records;
  uint64_t n = 0;
  BatchHeader h;
  while (std::fread(&h, sizeof h, 1, f.get()) == 1) {
    if (out.batches.size() == batchCount || h.count > rayCount - n)
      throw error("more rays than the header says (was the recording finished?)");
    records.resize(h.count);
    if (std::fread(records.data(), sizeof(Record), h.count, f.get()) != h.count)
      throw error("truncated batch");
    out.batches.push_back({n, h.count, h.flags});
    for (const Record& r : records) {
      out.ox[n] = r.o[0], out.oy[n] = r.o[1], out.oz[n] = r.o[2];
      out.dx[n] = r.d[0], out.dy[n] = r.d[1], out.dz[n] = r.d[2];
      out.tMax[n] = r.tMax;
      out.hitT[n] = r.hitT;
      out.geometry[n] = r.geometry;
      out.primitive[n] = r.primitive;
      out.mask[n] = r.mask;
      ++n;
    }
  }
  if (std::ferror(f.get())) throw error("read error");
  if (n != rayCount || out.batches.size() != batchCount)
    throw error("fewer rays than the header says (truncated?)");
  return out;
}

}  // namespace illum
