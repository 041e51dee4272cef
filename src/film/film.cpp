#include "film/film.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <limits>

namespace illum {

namespace {
constexpr const char* kAovNames[kAovCount] = {"albedo",   "normal", "depth",    "position",
                                              "variance", "spp",    "objectid", "materialid"};
constexpr uint32_t kNoSample = std::numeric_limits<uint32_t>::max();
}  // namespace

const char* aovName(Aov aov) { return kAovNames[int(aov)]; }

std::string parseAovList(const std::string& list, uint32_t& mask) {
  mask = 0;
  size_t begin = 0;
  while (begin <= list.size()) {
    size_t end = list.find(',', begin);
    if (end == std::string::npos) end = list.size();
    std::string name = list.substr(begin, end - begin);
    while (!name.empty() && name.front() == ' ') name.erase(name.begin());
    while (!name.empty() && name.back() == ' ') name.pop_back();
    if (!name.empty()) {
      int found = -1;
      for (int a = 0; a < kAovCount; ++a)
        if (name == kAovNames[a]) found = a;
      if (found < 0) {
        std::string known;
        for (const char* n : kAovNames) known += fmt::format("{}{}", known.empty() ? "" : ", ", n);
        return fmt::format("unknown AOV \"{}\" (known: {})", name, known);
      }
      mask |= 1u << found;
    }
    begin = end + 1;
  }
  return {};
}

FilmChannels FilmChannels::forAovs(uint32_t aovMask, bool matte, bool adaptive) {
  FilmChannels c;
  c.matte = matte;
  c.variance = adaptive || (aovMask & aovBit(Aov::Variance));
  c.albedo = aovMask & aovBit(Aov::Albedo);
  c.normal = aovMask & aovBit(Aov::Normal);
  c.surface = aovMask & (aovBit(Aov::Depth) | aovBit(Aov::Position));
  c.ids = aovMask & (aovBit(Aov::ObjectId) | aovBit(Aov::MaterialId));
  return c;
}

Film::Film(const PixelRegion& region, const FilmChannels& channels, uint32_t sampleBegin)
    : region_(region), channels_(channels), sampleBegin_(sampleBegin) {
  auto sums = [&](int n) {
    const int at = sumStride_;
    sumStride_ += n;
    return at;
  };
  auto counters = [&](int n) {
    const int at = counterStride_;
    counterStride_ += n;
    return at;
  };
  if (channels.matte) matteSum_ = sums(2), matteCounter_ = counters(1);
  if (channels.variance) varianceSum_ = sums(3);
  if (channels.albedo) albedoSum_ = sums(3);
  if (channels.normal) normalSum_ = sums(3);
  if (channels.surface) surfaceSum_ = sums(4), surfaceCounter_ = counters(1);
  if (channels.ids) idCounter_ = counters(3);
  sums_.resize(region.pixels() * size_t(sumStride_));
  counters_.resize(region.pixels() * size_t(counterStride_));
  clear();
}

void Film::clear() {
  std::fill(sums_.begin(), sums_.end(), ExactSum(0));
  std::fill(counters_.begin(), counters_.end(), 0u);
  if (channels_.ids)
    for (size_t p = 0; p < pixels(); ++p) counters_[p * counterStride_ + idCounter_] = kNoSample;
}

uint32_t Film::minCount() const {
  uint32_t m = pixels() ? kNoSample : 0;
  for (size_t p = 0; p < pixels(); ++p) m = std::min(m, count(p));
  return m;
}

uint32_t Film::maxCount() const {
  uint32_t m = 0;
  for (size_t p = 0; p < pixels(); ++p) m = std::max(m, count(p));
  return m;
}

uint64_t Film::totalSamples() const {
  uint64_t n = 0;
  for (size_t p = 0; p < pixels(); ++p) n += count(p);
  return n;
}

void Film::merge(const Film& other) {
  const PixelRegion& o = other.region();
  for (int y = o.y0; y < o.y1; ++y)
    for (int x = o.x0; x < o.x1; ++x) {
      const size_t from = other.index(x, y), to = index(x, y);
      for (int k = 0; k < sumStride_; ++k)
        sums_[to * sumStride_ + k] += other.sums_[from * sumStride_ + k];
      uint32_t* c = &counters_[to * counterStride_];
      const uint32_t* oc = &other.counters_[from * counterStride_];
      c[kCount] += oc[kCount];
      if (matteCounter_ >= 0) c[matteCounter_] += oc[matteCounter_];
      if (surfaceCounter_ >= 0) c[surfaceCounter_] += oc[surfaceCounter_];
      if (idCounter_ >= 0 && oc[idCounter_] < c[idCounter_])
        for (int k = 0; k < 3; ++k) c[idCounter_ + k] = oc[idCounter_ + k];
    }
  sampleBegin_ = std::min(sampleBegin_, other.sampleBegin_);
}

double Film::relativeError(size_t pixel, double floor) const {
  const uint32_t n = count(pixel);
  if (n < 2 || varianceSum_ < 0) return std::numeric_limits<double>::infinity();
  const ExactSum* s = &sums_[pixel * sumStride_];
  double worst = 0;
  for (int k = 0; k < 3; ++k) {
    const double mean = fromExact(s[k], kRadianceFrac) / n;
    const double meanSquare = fromExact(s[varianceSum_ + k], kSquareFrac) / n;
    const double sampleVariance = std::max(0.0, meanSquare - mean * mean) * n / (n - 1);
    worst = std::max(worst, std::sqrt(sampleVariance / n) / std::max(std::abs(mean), floor));
  }
  return worst;
}

FilmImage Film::resolve(uint32_t aovMask) const {
  FilmImage out;
  out.region = region_;
  const int w = width(), h = height();
  out.rgba = ImageRGBA(w, h);
  auto plane = [&](const char* name) -> std::vector<float>& {
    out.planes.push_back({name, std::vector<float>(pixels(), 0.0f)});
    return out.planes.back().values;
  };
  auto wants = [&](Aov a) { return (aovMask & aovBit(a)) != 0; };
  // The planes in a fixed order, AOV by AOV; the pointers stay valid once all are added.
  std::vector<std::pair<Aov, int>> order;
  auto add = [&](Aov a, std::initializer_list<const char*> names) {
    if (!wants(a)) return;
    order.emplace_back(a, int(out.planes.size()));
    for (const char* n : names) plane(n);
  };
  add(Aov::Albedo, {"albedo.R", "albedo.G", "albedo.B"});
  add(Aov::Normal, {"N.X", "N.Y", "N.Z"});
  add(Aov::Depth, {"Z"});
  add(Aov::Position, {"P.X", "P.Y", "P.Z"});
  add(Aov::Variance, {"variance.R", "variance.G", "variance.B"});
  add(Aov::Spp, {"spp"});
  add(Aov::ObjectId, {"objectid"});
  add(Aov::MaterialId, {"materialid"});

  // Each pixel on its own, rows in parallel (a 512x512 lookdev pass resolves after every pass).
  tbb::parallel_for(tbb::blocked_range<int>(0, h, 16), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y)
      for (int x = 0; x < w; ++x)
        resolvePixel(size_t(y) * size_t(w) + size_t(x), out.rgba.at(x, y), order, out.planes);
  });
  return out;
}

void Film::resolvePixel(size_t p, float* px, const std::vector<std::pair<Aov, int>>& order,
                        std::vector<FilmImage::Plane>& planes) const {
  const ExactSum* s = &sums_[p * sumStride_];
  const uint32_t* c = &counters_[p * counterStride_];
  const uint32_t n = c[kCount];
  const double inv = n ? 1.0 / n : 0.0;
  if (n) {
    for (int k = 0; k < 3; ++k) px[k] = float(fromExact(s[k], kRadianceFrac) * inv);
    double a = fromExact(s[3], kRadianceFrac);
    if (matteSum_ >= 0 && c[matteCounter_] > 0) {
      const double unshadowed = fromExact(s[matteSum_], kRadianceFrac);
      const double shadowed = fromExact(s[matteSum_ + 1], kRadianceFrac);
      if (unshadowed > 0) a += c[matteCounter_] * std::clamp(1.0 - shadowed / unshadowed, 0.0, 1.0);
    }
    px[3] = float(a * inv);
  }
  for (const auto& [aov, first] : order) {
    auto at = [&, first = first](int k) -> float& { return planes[size_t(first + k)].values[p]; };
    switch (aov) {
      case Aov::Albedo:
        for (int k = 0; k < 3; ++k)
          at(k) = float(fromExact(s[albedoSum_ + k], kRadianceFrac) * inv);
        break;
      case Aov::Normal:
        for (int k = 0; k < 3; ++k)
          at(k) = float(fromExact(s[normalSum_ + k], kRadianceFrac) * inv);
        break;
      case Aov::Depth:
      case Aov::Position: {
        // Averaged over the samples whose camera ray met a surface; 1e10 (Cycles' value for
        // the background) and 0 where none did.
        const uint32_t hits = c[surfaceCounter_];
        const double hinv = hits ? 1.0 / hits : 0.0;
        if (aov == Aov::Depth)
          at(0) = hits ? float(fromExact(s[surfaceSum_], kDistanceFrac) * hinv) : 1e10f;
        else
          for (int k = 0; k < 3; ++k)
            at(k) = float(fromExact(s[surfaceSum_ + 1 + k], kDistanceFrac) * hinv);
        break;
      }
      case Aov::Variance:
        // The variance of the mean: the sample variance over n. Needs two samples (0 before).
        for (int k = 0; k < 3; ++k) {
          if (n < 2) continue;
          const double mean = fromExact(s[k], kRadianceFrac) * inv;
          const double meanSquare = fromExact(s[varianceSum_ + k], kSquareFrac) * inv;
          at(k) = float(std::max(0.0, meanSquare - mean * mean) / (n - 1));
        }
        break;
      case Aov::Spp:
        at(0) = float(n);
        break;
      case Aov::ObjectId:
        at(0) = c[idCounter_] == kNoSample ? 0.0f : float(c[idCounter_ + 1]);
        break;
      case Aov::MaterialId:
        at(0) = c[idCounter_] == kNoSample ? 0.0f : float(c[idCounter_ + 2]);
        break;
      default:
        break;
    }
  }
}

}  // namespace illum
