#include "film/checkpoint.h"

#include <fmt/format.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "core/hash.h"
#include "core/mapped_file.h"
#include "film/atomic_file.h"

namespace fs = std::filesystem;

namespace illum {

namespace {

constexpr const char* kMagic = "illum checkpoint 1\n";

// The binary part: region, channel flags, sample begin, counters, sums.
struct BinaryHeader {
  int32_t x0, y0, x1, y1;
  uint8_t matte, variance, albedo, normal, surface, ids, pad0 = 0, pad1 = 0;
  uint32_t sampleBegin;
  uint64_t counters, sums;
};

void append(std::string& out, const void* data, size_t n) {
  out.append(static_cast<const char*>(data), n);
}

}  // namespace

fs::path checkpointPath(const fs::path& output) {
  fs::path p = output;
  p += ".checkpoint";
  return p;
}

std::string writeCheckpoint(const fs::path& path, const Film& film,
                            const CheckpointFields& fields) {
  std::string header = kMagic;
  for (const auto& [k, v] : fields) {
    if (k.find_first_of("=\n") != std::string::npos || v.find('\n') != std::string::npos)
      return fmt::format("cannot write checkpoint {}: field \"{}\" has a newline or '='",
                         path.string(), k);
    header += k + "=" + v + "\n";
  }
  header += "\n";
  const PixelRegion& r = film.region();
  const FilmChannels& c = film.channels();
  BinaryHeader b{r.x0,
                 r.y0,
                 r.x1,
                 r.y1,
                 c.matte,
                 c.variance,
                 c.albedo,
                 c.normal,
                 c.surface,
                 c.ids,
                 0,
                 0,
                 film.sampleBegin(),
                 film.rawCounters().size(),
                 film.rawSums().size()};
  return detail::writeAtomically(path, "checkpoint", [&](const fs::path& tmp) -> std::string {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return "cannot create it";
    std::string head = header;
    append(head, &b, sizeof b);
    uint64_t h = hashBytes(head.data(), head.size());
    const auto& counters = film.rawCounters();
    const auto& sums = film.rawSums();
    h = hashBytes(counters.data(), counters.size() * sizeof(uint32_t), h);
    h = hashBytes(sums.data(), sums.size() * sizeof(ExactSum), h);
    out.write(head.data(), std::streamsize(head.size()));
    out.write(reinterpret_cast<const char*>(counters.data()),
              std::streamsize(counters.size() * sizeof(uint32_t)));
    out.write(reinterpret_cast<const char*>(sums.data()),
              std::streamsize(sums.size() * sizeof(ExactSum)));
    out.write(reinterpret_cast<const char*>(&h), sizeof h);
    out.close();
    if (!out) return "write failed (disk full?)";
    return {};
  });
}

std::string readCheckpoint(const fs::path& path, Film& film, CheckpointFields& fields) {
  auto fail = [&](const std::string& why) {
    return fmt::format("cannot read checkpoint {}: {}", path.string(), why);
  };
  std::error_code ec;
  if (std::string why = notReadableFileWhy(path); !why.empty()) return fail(why);
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail("cannot open it");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (data.compare(0, std::strlen(kMagic), kMagic) != 0) return fail("not an illum checkpoint");
  const size_t end = data.find("\n\n");
  if (end == std::string::npos) return fail("truncated header");
  fields.clear();
  std::istringstream lines(data.substr(std::strlen(kMagic), end + 1 - std::strlen(kMagic)));
  for (std::string line; std::getline(lines, line);) {
    const size_t eq = line.find('=');
    if (eq == std::string::npos) return fail("malformed header line \"" + line + "\"");
    fields[line.substr(0, eq)] = line.substr(eq + 1);
  }
  size_t at = end + 2;
  BinaryHeader b;
  if (data.size() < at + sizeof b + 8) return fail("truncated");
  std::memcpy(&b, data.data() + at, sizeof b);
  const PixelRegion region{b.x0, b.y0, b.x1, b.y1};
  const FilmChannels channels{bool(b.matte),  bool(b.variance), bool(b.albedo),
                              bool(b.normal), bool(b.surface),  bool(b.ids)};
  if (region.empty() || region.x0 < 0 || region.y0 < 0 || region.x1 > 65536 || region.y1 > 65536)
    return fail("unusable region");
  Film result(region, channels, b.sampleBegin);
  if (result.rawCounters().size() != b.counters || result.rawSums().size() != b.sums)
    return fail("its sizes do not match its region and channels");
  const size_t counterBytes = b.counters * sizeof(uint32_t), sumBytes = b.sums * sizeof(ExactSum);
  if (data.size() != at + sizeof b + counterBytes + sumBytes + 8)
    return fail("truncated or has trailing data");
  uint64_t stored;
  std::memcpy(&stored, data.data() + data.size() - 8, 8);
  {
    // As the writer hashed it: header, counters and sums in three chained calls.
    const size_t head = at + sizeof b;
    uint64_t h = hashBytes(data.data(), head);
    h = hashBytes(data.data() + head, counterBytes, h);
    h = hashBytes(data.data() + head + counterBytes, sumBytes, h);
    if (h != stored) return fail("damaged (its hash does not match)");
  }
  at += sizeof b;
  std::memcpy(result.rawCounters().data(), data.data() + at, counterBytes);
  std::memcpy(result.rawSums().data(), data.data() + at + counterBytes, sumBytes);
  film = std::move(result);
  return {};
}

}  // namespace illum
