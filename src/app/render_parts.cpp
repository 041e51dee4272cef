#include "app/render_parts.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <vector>

#include "core/hash.h"
#include "core/version.h"
#include "scene/mtl_parser.h"

namespace illum {

namespace {

bool parseInt(const std::string& s, size_t from, size_t to, long long& out) {
  const char* first = s.data() + from;
  const char* last = s.data() + to;
  auto [end, ec] = std::from_chars(first, last, out);
  return first != last && ec == std::errc() && end == last;
}

uint64_t hashFile(const std::string& path, uint64_t h) {
  // Only a regular file's bytes: the loader refused anything else (a FIFO, a device), and
  // opening it here blocked the render, or read /dev/zero for ever.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return hashBytes("(not a regular file)", 20, hashBytes(path.data(), path.size(), h));
  std::ifstream in(path, std::ios::binary);
  if (!in) return hashBytes("(unreadable)", 12, hashBytes(path.data(), path.size(), h));
  std::vector<char> buffer(1 << 20);
  while (in) {
    in.read(buffer.data(), std::streamsize(buffer.size()));
    h = hashBytes(buffer.data(), size_t(in.gcount()), h);
  }
  return h;
}

struct Hasher {
  uint64_t h = 0x9e3779b97f4a7c15ull;
  void add(const std::string& s) { h = hashBytes(s.data(), s.size(), h); }
  void add(float v) { h = hashBytes(&v, sizeof v, h); }
  void add(const Vec3f& v) {
    for (int k = 0; k < 3; ++k) add(v[k]);
  }
  void add(int v) { h = hashBytes(&v, sizeof v, h); }
};

std::string channelsName(const FilmChannels& c) {
  std::string s;
  for (auto [on, name] : {std::pair{c.matte, "matte"},
                          {c.variance, "variance"},
                          {c.albedo, "albedo"},
                          {c.normal, "normal"},
                          {c.surface, "surface"},
                          {c.ids, "ids"}})
    if (on) {
      if (!s.empty()) s += ',';
      s += name;
    }
  return s.empty() ? "rgba" : "rgba," + s;
}

}  // namespace

std::string tileRegion(const std::string& spec, int width, int height, PixelRegion& out) {
  const size_t slash = spec.find('/');
  long long k = -1, n = 0;
  if (slash == std::string::npos || !parseInt(spec, 0, slash, k) ||
      !parseInt(spec, slash + 1, spec.size(), n) || n < 1 || k < 0 || k >= n)
    return fmt::format("--tile expects K/N with 0 <= K < N, e.g. 0/4, not '{}'", spec);
  long long columns = 1;
  for (long long c = 1; c * c <= n; ++c)
    if (n % c == 0) columns = c;
  const long long rows = n / columns;
  if (columns > width || rows > height)
    return fmt::format("--tile {}: {} x {} tiles do not fit a {}x{} image", spec, columns, rows,
                       width, height);
  const long long col = k % columns, row = k / columns;
  auto edge = [](long long i, long long size, long long count) { return int(i * size / count); };
  out = {edge(col, width, columns), edge(row, height, rows), edge(col + 1, width, columns),
         edge(row + 1, height, rows)};
  return {};
}

std::string cropRegion(const int (&b)[4], int width, int height, PixelRegion& out) {
  out = {b[0], b[1], b[2], b[3]};
  if (out.x0 < 0 || out.y0 < 0 || out.x1 > width || out.y1 > height || out.empty())
    return fmt::format(
        "--crop {} {} {} {} is not a non-empty region inside the {}x{} image (X0 Y0 X1 Y1, "
        "half-open: 0 <= X0 < X1 <= width, 0 <= Y0 < Y1 <= height)",
        b[0], b[1], b[2], b[3], width, height);
  return {};
}

std::string sampleRange(const std::string& spec, uint32_t& begin, uint32_t& end) {
  const size_t colon = spec.find(':');
  long long a = -1, b = -1;
  if (colon == std::string::npos || !parseInt(spec, 0, colon, a) ||
      !parseInt(spec, colon + 1, spec.size(), b) || a < 0 || b <= a || b > (1 << 24))
    return fmt::format("--samples expects A:B with 0 <= A < B <= 16777216, e.g. 0:64, not '{}'",
                       spec);
  begin = uint32_t(a);
  end = uint32_t(b);
  return {};
}

namespace {

// The camera the render uses: the stage's for a lookdev scene, else the planned one (the auto
// view chosen, or the scene file's), once the scene is built.
const Camera& effectiveCamera(const PreparedScene& scene) {
  if (scene.lookdev || scene.renderScene) return scene.render().camera;
  return scene.plan.camera;
}

std::string cameraIdentity(const PreparedScene& scene) {
  const Camera& c = effectiveCamera(scene);
  auto v = [](const Vec3f& p) { return fmt::format("({}, {}, {})", p.x, p.y, p.z); };
  return c.orthographic ? fmt::format("orthographic from {} forward {} up {} height {}",
                                      v(c.origin), v(c.forward), v(c.up), 2 * c.halfHeight)
                        : fmt::format("perspective from {} forward {} up {} tan(fov/2) {}",
                                      v(c.origin), v(c.forward), v(c.up), c.tanHalfFovY);
}

std::string lookdevIdentity(const PreparedScene& scene) {
  const LookdevDesc& l = scene.description.lookdev;
  if (!l.given) return "off";
  return fmt::format("material={} ball={} ground={} closeup={} check={}", l.material, l.ball,
                     l.ground, l.closeup, l.check);
}

}  // namespace

std::string sceneHash(const PreparedScene& scene) {
  const SceneDescription& d = scene.description;
  Hasher h;
  // Every file read, by its bytes: the OBJ (or lookdev library) and the files it `call`s, the
  // MTL libraries, the texture maps, the spectral files and the environment map. Texture
  // contents rather than size and mtime: a copy of the scene (another farm node, a restored
  // backup) keeps its identity, and an edit that keeps the size and the second is still seen;
  // reading them again costs one pass over files the render has just loaded.
  h.h = hashFile(d.objPath.string(), h.h);
  for (size_t i = 1; i < scene.model.obj.files.size(); ++i) {
    h.add(std::string("call"));
    h.h = hashFile(scene.model.obj.files[i], h.h);
  }
  for (const MtlLibrary& lib : scene.model.libraries) h.h = hashFile(lib.path, h.h);
  for (MtlMaterial m : scene.model.materials) {
    h.add(m.name);
    forEachTextureMap(m, [&](TextureMap& t) {
      h.add(t.resolvedPath.empty() ? std::string("(missing)") : std::string("map"));
      if (!t.resolvedPath.empty()) h.h = hashFile(t.resolvedPath, h.h);
    });
    for (const std::optional<ColorValue>* c : {&m.Ka, &m.Kd, &m.Ks, &m.Tf, &m.Ke})
      if (*c && (*c)->form == ColorValue::Form::Spectral && !(*c)->spectralPath.empty())
        h.h = hashFile((*c)->spectralPath, h.h);
  }
  h.add(std::string(policyName(scene.policy)));
  h.add(d.render.ambient);
  // The camera as rendered (after the auto view, --view and --up; resolution apart).
  h.add(cameraIdentity(scene));
  const Camera& c = effectiveCamera(scene);
  for (const Vec3f& v : {c.origin, c.forward, c.right, c.up}) h.add(v);
  for (float v : {c.tanHalfFovY, c.halfHeight}) h.add(v);
  h.add(lookdevIdentity(scene));
  const EnvironmentDesc& e = d.environment;
  h.add(int(e.given));
  h.add(e.color.value_or(Vec3f(NAN)));
  h.add(e.map.string());
  if (!e.map.empty()) h.h = hashFile(e.map.string(), h.h);
  h.add(e.intensity);
  h.add(e.rotation);
  for (const LightDesc& l : d.lights) {
    h.add(int(l.type));
    for (const Vec3f& v : {l.color, l.position, l.direction, l.corner, l.edge1, l.edge2}) h.add(v);
    for (float v : {l.intensity, l.coneAngle, l.coneFalloff, l.radius}) h.add(v);
    h.add(int(l.twoSided));
  }
  return fmt::format("{:016x}", h.h);
}

CheckpointFields renderIdentity(const PreparedScene& scene, const RenderSettings& s) {
  CheckpointFields f;
  f["version"] = ILLUM_VERSION;
  f["sceneHash"] = sceneHash(scene);
  f["seed"] = std::to_string(s.seed);
  f["resolution"] = fmt::format("{}x{}", s.width, s.height);
  f["maxDepth"] = std::to_string(s.maxDepth);
  f["sampler"] = s.independentSamples ? "independent" : "sobol";
  f["camera"] = cameraIdentity(scene);
  f["lookdev"] = lookdevIdentity(scene);
  f["clampIndirect"] = s.clampIndirect > 0 ? fmt::format("{}", s.clampIndirect) : "off";
  f["noiseThreshold"] = s.adaptive() ? fmt::format("{}", s.noiseThreshold) : "off";
  f["adaptiveMinSpp"] = s.adaptive() ? std::to_string(s.adaptiveMinSpp) : "off";
  bool matte = false;
  for (const MaterialParams& m : scene.render().materials) matte |= m.matte;
  f["channels"] = channelsName(FilmChannels::forAovs(s.aovMask, matte, s.adaptive()));
  std::string aovs;
  for (int a = 0; a < kAovCount; ++a) {
    if (!(s.aovMask & (1u << a))) continue;
    if (!aovs.empty()) aovs += ',';
    aovs += aovName(Aov(a));
  }
  f["aovs"] = aovs.empty() ? "none" : aovs;
  const PixelRegion r = s.fullRegion();
  f["region"] = fmt::format("{} {} {} {}", r.x0, r.y0, r.x1, r.y1);
  f["samples"] = fmt::format("{} {}", s.sampleBegin, s.spp);
  return f;
}

bool isRenderMetadata(const std::string& key) {
  static const std::set<std::string> perPart = {
      "illum/commandLine",   "illum/host",        "illum/jobId",        "illum/spp",
      "illum/sppRequested",  "illum/samplesDone", "illum/samplesTotal", "illum/threads",
      "illum/region",        "illum/samples",     "illum/stoppedBy",    "illum/complete",
      "illum/renderSeconds", "illum/parts",       "illum/mergedFrom"};
  return key == "software" || (key.rfind("illum/", 0) == 0 && !perPart.count(key));
}

std::string capDateNow() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y:%m:%d %H:%M:%S", std::gmtime(&t));
  return buf;
}

std::string identityMismatch(const CheckpointFields& stored, const CheckpointFields& wanted,
                             bool includeParts, const std::string& whose) {
  // In map order, but the field the user changed before those it implies: lookdev first (the
  // stage sets the camera), then adaptiveMinSpp (it means something only when both renders
  // have a noise threshold) and channels (which follow from the AOVs, the noise threshold and
  // the scene's materials) last.
  std::vector<const std::pair<const std::string, std::string>*> order;
  auto add = [&](const char* key) {
    if (auto it = wanted.find(key); it != wanted.end()) order.push_back(&*it);
  };
  add("lookdev");
  for (const auto& entry : wanted)
    if (entry.first != "lookdev" && entry.first != "adaptiveMinSpp" && entry.first != "channels")
      order.push_back(&entry);
  add("adaptiveMinSpp");
  add("channels");
  for (const auto* entry : order) {
    const auto& [key, value] = *entry;
    if (isPartKey(key) && (!includeParts || (key != "region" && key != "samples"))) continue;
    if (key == "samples") {
      // A resume may ask for more samples than the checkpoint's render did: only the first
      // sample index must match.
      auto first = [](const std::string& v) { return v.substr(0, v.find(' ')); };
      auto it = stored.find(key);
      if (it == stored.end() || first(it->second) != first(value))
        return fmt::format("its sample range starts at {}, {} at {}",
                           it == stored.end() ? "?" : first(it->second), whose, first(value));
      continue;
    }
    auto it = stored.find(key);
    if (it == stored.end()) return fmt::format("it has no {}", key);
    if (it->second != value)
      return fmt::format("its {} is {}, {} is {}", key, it->second, whose, value);
  }
  return {};
}

}  // namespace illum
