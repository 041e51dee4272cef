#include "texture/textures.h"

#include <OpenImageIO/ustring.h>
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <mutex>
#include <vector>

namespace illum {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

int findChannel(const std::vector<std::string>& names, std::initializer_list<const char*> want) {
  for (const char* w : want)
    for (size_t i = 0; i < names.size(); ++i)
      if (lower(names[i]) == w) return int(i);
  return -1;
}

inline float finiteOr0(float v) { return std::isfinite(v) ? v : 0.0f; }

}  // namespace

Textures::Textures(TextureCache* cache) {
  if (!cache) {
    ownedCache_ = std::make_unique<TextureCache>();
    cache = ownedCache_.get();
  }
  cache_ = cache;
  // A private TextureSystem (not OIIO's process-wide one), so independent scenes/tests never
  // share handles or stale file state.
  ts_ = OIIO::TextureSystem::create(false);
  ts_->attribute("automip", 0);   // every file is our mip-mapped .tx
  ts_->attribute("autotile", 0);  // and tiled
  ts_->attribute("max_memory_MB", 2048.0f);
  ts_->attribute("gray_to_rgb", 0);  // channels are mapped by us (Entry::ch*)
}

Textures::~Textures() {
  if (!ts_) return;
#ifdef ILLUM_SANITIZED
  // OpenImageIO 2.4's TextureSystem::destroy deletes its implementation with the size of the
  // base class (AddressSanitizer: new-delete-type-mismatch inside libOpenImageIO), a library bug
  // that AddressSanitizer 14 offers no suppression for (tools/sanitizers/asan.supp). Sanitizer
  // builds keep the system instead, reachable from here so LeakSanitizer does not count it; its
  // files are closed first.
  ts_->invalidate_all(true);
  // Never destroyed (a static vector would be freed before LeakSanitizer's exit check).
  static std::mutex* keptMutex = new std::mutex;
  static auto* kept = new std::vector<OIIO::TextureSystem*>;
  std::lock_guard lock(*keptMutex);
  kept->push_back(ts_);
#else
  OIIO::TextureSystem::destroy(ts_, true);
#endif
}

Textures::Perthread* Textures::threadInfo() const { return ts_->get_perthread_info(); }

Textures::OwnedThreadInfo Textures::newThreadInfo() const {
  return OwnedThreadInfo(ts_->create_thread_info(), ThreadInfoDeleter{this});
}

void Textures::destroyThreadInfo(Perthread* p) const {
  if (p) ts_->destroy_thread_info(p);
}

namespace {
// What the cache converts a map's image to: colour or data, and its colour space rules.
TextureRequest requestFor(const TextureMap& map, TextureRole role) {
  TextureRequest request;
  request.colorData = mtl::isColorRole(role);
  request.colorspace = map.options.colorspace;
  request.forceSrgb = request.colorData && map.options.colorCorrection;
  return request;
}
}  // namespace

void Textures::prepare(const std::vector<std::pair<const TextureMap*, TextureRole>>& maps) {
  std::vector<std::pair<std::string, TextureRequest>> items;
  for (const auto& [map, role] : maps)
    if (map && !map->resolvedPath.empty())
      items.emplace_back(map->resolvedPath, requestFor(*map, role));
  cache_->prepare(items);
}

int Textures::add(const TextureMap& map, TextureRole role, Diagnostics& diagnostics,
                  const TextureAddOptions& addOptions) {
  const std::string& path = map.resolvedPath;
  // At the map's statement where there is one (file:line), else without a place.
  auto warnAtMap = [&](const std::string& msg, std::string_view category) {
    if (!addOptions.mtlFile.empty() && map.loc.line > 0)
      diagnostics.warn(addOptions.mtlFile, int(map.loc.line), 0, msg, category);
    else
      diagnostics.warn(msg, category);
  };
  auto warnOnce = [&](const std::string& key, const std::string& msg) {
    if (warnedFiles_.insert(key).second) warnAtMap(msg, "texture");
  };
  if (path.empty()) {
    warnOnce("missing:" + map.file,
             fmt::format("{} '{}': texture not found; the map is ignored", map.keyword, map.file));
    return -1;
  }

  const TextureOptions& o = map.options;
  const TextureRequest request = requestFor(map, role);
  // An unusable cache directory is said once, not hidden (textures still convert elsewhere).
  if (!cache_->directoryWarning().empty() && warnedFiles_.insert("cache-directory").second)
    diagnostics.warn(cache_->directoryWarning(), "texture-cache");
  if (!cache_->limitWarning().empty() && warnedFiles_.insert("cache-limit").second)
    diagnostics.warn(cache_->limitWarning(), "texture-cache");
  std::string error;
  auto cached = cache_->get(path, request, &error);
  if (!cached) {
    warnOnce("bad:" + path,
             fmt::format("{} '{}': {}; the map is ignored", map.keyword, map.file, error));
    return -1;
  }

  Entry e;
  e.info.keyword = map.keyword;
  e.info.file = map.file;
  e.info.resolvedPath = path;
  e.info.txPath = cached->txPath.string();
  e.info.converted = !cached->reused;
  e.info.colorspace = cached->colorspace.empty() ? std::string("Raw") : cached->colorspace;
  e.info.role = role;
  e.info.width = cached->width;
  e.info.height = cached->height;
  e.info.channels = cached->channels;
  e.info.options = o;

  e.handle = ts_->get_texture_handle(OIIO::ustring(e.info.txPath));
  if (!e.handle || !ts_->good(e.handle)) {
    warnOnce("bad:" + path, fmt::format("{} '{}': cannot open cached texture {}: {}", map.keyword,
                                        map.file, e.info.txPath, ts_->geterror()));
    return -1;
  }

  // Channel layout from the source names: grey images feed R = G = B.
  const auto& names = cached->channelNames;
  e.nch = cached->channels;
  if (e.nch >= 3) {
    e.chR = std::max(0, findChannel(names, {"r", "red"}));
    e.chG = findChannel(names, {"g", "green"});
    e.chB = findChannel(names, {"b", "blue"});
    if (e.chG < 0) e.chG = 1;
    if (e.chB < 0) e.chB = 2;
    e.chA = findChannel(names, {"a", "alpha"});
    if (e.chA < 0 && e.nch == 4) e.chA = 3;
  } else {
    e.chR = e.chG = e.chB = 0;
    e.chA = e.nch == 2 ? 1 : -1;
  }

  // -imfchan (spec §2.7): defaults per role; m or z absent → l with one warning.
  char ch = 0;
  if (!mtl::isColorRole(role) && role != TextureRole::Normal) {
    ch = map.options.imfchan ? map.options.imfchan : mtl::defaultImfchan(role);
    if (!ch) ch = 'l';
  }
  int zCh = findChannel(names, {"z", "depth"});
  if (ch == mtl::kAlphaIfPresent) ch = e.chA >= 0 ? 'm' : 'l';
  const bool noChannel = ch == mtl::kAlphaOrOne && e.chA < 0;  // (lookupScalar: not applied)
  if (ch == mtl::kAlphaOrOne) ch = e.chA >= 0 ? 'm' : 0;
  if (ch == 'm' && e.chA < 0) {
    warnAtMap(fmt::format("{} '{}': -imfchan m but the image has no alpha; using l", map.keyword,
                          map.file),
              "texture-imfchan");
    ch = 'l';
  }
  if (ch == 'z' && zCh < 0) {
    warnAtMap(fmt::format("{} '{}': -imfchan z but the image has no Z channel; using l",
                          map.keyword, map.file),
              "texture-imfchan");
    ch = 'l';
  }
  switch (ch) {
    case 'r':
      e.scalarCh = e.chR;
      break;
    case 'g':
      e.scalarCh = e.chG;
      break;
    case 'b':
      e.scalarCh = e.chB;
      break;
    case 'm':
      e.scalarCh = e.chA;
      break;
    case 'z':
      e.scalarCh = zCh;
      break;
    default:
      e.scalarCh = (e.nch >= 3) ? -1 : 0;
      break;  // l; grey: its only colour channel
  }
  if (noChannel) e.scalarCh = kNoChannel;
  e.info.imfchan = ch;

  e.scale = o.scale;
  // A tiled map repeats with period 1, so its offset is taken modulo 1: exact (fmod is), so a
  // whole-number offset changes nothing, and a huge one (-o 1e30) no longer swamps the uv in
  // float or overflows the lookup. A -clamp on map keeps its offset as written.
  e.offset = o.clamp ? o.offset
                     : Vec3f(std::fmod(o.offset.x, 1.0f), std::fmod(o.offset.y, 1.0f),
                             std::fmod(o.offset.z, 1.0f));
  e.turb = o.turbulence;
  e.clamp = o.clamp;
  e.mmBase = o.mmBase;
  e.mmGain = o.mmGain;
  e.bm = role == TextureRole::Bump ? o.bumpMultiplier : 1.0f;
  e.notApplied = (role == TextureRole::Decal || role == TextureRole::Bump) ? 0.0f : 1.0f;

  // Per-map filter options (DESIGN.md §5, spec §2.7 option table).
  OIIO::TextureOpt& t = e.opt;
  // -clamp on: the coverage test in mapCoords alone decides where the map applies (spec §2.7),
  // and inside it the filter sees the edge texels repeated (so it never wraps around the edge,
  // and never blends in a black outside: the last texels keep their value); off: periodic
  // tiling.
  t.swrap = t.twrap = o.clamp ? OIIO::TextureOpt::WrapClamp : OIIO::TextureOpt::WrapPeriodic;
  t.mipmode = OIIO::TextureOpt::MipModeAniso;
  // map_aat on → the higher-quality filter: bicubic magnification and more anisotropic probes.
  // Height maps are always bicubic: bilinear gives a piecewise-constant slope, which bump
  // mapping turns into visible facets at every texel.
  t.interpmode = (addOptions.highQuality || role == TextureRole::Bump)
                     ? OIIO::TextureOpt::InterpSmartBicubic
                     : OIIO::TextureOpt::InterpBilinear;
  t.anisotropic = addOptions.highQuality ? 32 : 8;
  // -boost b: filter width × 1/(1+b) (like a negative LOD bias). -blendu/-blendv off: no
  // filtering along that axis (width 0 → point sampled in s or t).
  const float boost = 1.0f / (1.0f + std::max(o.boost, 0.0f));
  t.swidth = o.blendu ? boost : 0.0f;
  t.twidth = o.blendv ? boost : 0.0f;
  // -texres R: the finest level used is capped at about R texels across, by a blur of one
  // R-texel (1/R of the image) on each axis where R is below the image resolution.
  if (o.texres > 0) {
    if (o.texres < cached->width) t.sblur = 1.0f / float(o.texres);
    if (o.texres < cached->height) t.tblur = 1.0f / float(o.texres);
  }
  t.fill = 0.0f;

  entries_.push_back(std::move(e));
  return int(entries_.size() - 1);
}

bool Textures::mapCoords(const Entry& e, const TexCoord& tc, float st[6]) const {
  Vec3f uv = mtl::mapTexcoord(tc.uvw, e.scale, e.offset, e.turb, tc.objectP);
  if (e.clamp && !mtl::insideClampRegion(uv)) return false;
  // OIIO's t runs top to bottom: (s, t) = (u', 1 − v'); the derivatives follow the chain rule
  // (turbulence is ignored in the footprint).
  st[0] = uv.x;
  st[1] = 1.0f - uv.y;
  st[2] = e.scale.x * tc.dudx;   // ds/dx
  st[3] = -e.scale.y * tc.dvdx;  // dt/dx
  st[4] = e.scale.x * tc.dudy;   // ds/dy
  st[5] = -e.scale.y * tc.dvdy;  // dt/dy
  return true;
}

bool Textures::fetch(const Entry& e, Perthread* thread, OIIO::TextureOpt& opt, const float st[6],
                     int first, int n, float* out, float* dds, float* ddt) const {
  opt.firstchannel = first;
  if (!std::isfinite(st[0]) || !std::isfinite(st[1])) return false;
  float d[4] = {st[2], st[3], st[4], st[5]};
  // A footprint OIIO cannot measure (a NaN or Inf derivative, from a huge -s say) is a point.
  for (float& x : d)
    if (!std::isfinite(x)) d[0] = d[1] = d[2] = d[3] = 0;
  // A footprint wider than 10^4 textures (a huge -s) is the texture's average anyway; longer
  // ones overflow when OIIO squares them in float and its ellipse becomes NaN.
  const double widest = std::max(double(d[0]) * d[0] + double(d[1]) * d[1],
                                 double(d[2]) * d[2] + double(d[3]) * d[3]);
  if (widest > 1e8) {
    const float shrink = float(1e4 / std::sqrt(widest));
    for (float& x : d) x *= shrink;
  }
  if (opt.sblur > 0 || opt.tblur > 0) {
    // With a blur (sharpness, -texres) OIIO asserts that the footprint's ellipse has two
    // positive axes: a degenerate one (all derivatives 0, which OIIO would point-sample
    // ignoring the blur, or dx and dy along one line, e.g. `-s 1 0 1` or a uv that varies
    // along one axis only) gets a small isotropic part.
    const double lx = double(d[0]) * d[0] + double(d[1]) * d[1];
    const double ly = double(d[2]) * d[2] + double(d[3]) * d[3];
    const double area = std::fabs(double(d[0]) * d[3] - double(d[1]) * d[2]);
    const double longest = std::max(lx, ly);
    // (Lengths below 1e-8 vanish when OIIO squares them in float.)
    if (!(area > 1e-6 * longest) || longest < 1e-16) {
      const float floor = std::max(1e-8f, float(1e-3 * std::sqrt(longest)));
      d[0] += floor;
      d[3] += floor;
    }
  }
  bool ok =
      ts_->texture(e.handle, thread, opt, st[0], st[1], d[0], d[1], d[2], d[3], n, out, dds, ddt);
  if (!ok) (void)ts_->geterror();  // clear the per-thread error; the caller returns "not applied"
  return ok;
}

TexColor Textures::colorAt(const Entry& e, Perthread* thread, OIIO::TextureOpt& opt,
                           const float st[6], bool remap) const {
  TexColor r;
  const int hi = std::max({e.chR, e.chG, e.chB, e.chA});
  float px[16] = {};
  if (!fetch(e, thread, opt, st, 0, hi + 1, px, nullptr, nullptr)) return r;
  const Vec3f rgb(px[e.chR], px[e.chG], px[e.chB]);
  r.rgb = remap ? mtl::remapValue(rgb, e.mmBase, e.mmGain) : rgb;
  r.alpha = e.chA >= 0 ? px[e.chA] : 1.0f;
  r.applied = true;
  return r;
}

TexColor Textures::lookup(Perthread* thread, int id, const TexCoord& tc) const {
  TexColor r;
  if (id < 0 || size_t(id) >= entries_.size()) return r;
  const Entry& e = entries_[size_t(id)];
  float st[6];
  if (!mapCoords(e, tc, st)) return r;
  OIIO::TextureOpt opt = e.opt;
  return colorAt(e, thread, opt, st, true);
}

TexColor Textures::lookupImage(Perthread* thread, int id, float s, float t, float dsdx, float dtdx,
                               float dsdy, float dtdy, float sblur, float tblur) const {
  TexColor r;
  if (id < 0 || size_t(id) >= entries_.size()) return r;
  const Entry& e = entries_[size_t(id)];
  OIIO::TextureOpt opt = e.opt;
  opt.sblur = std::max(opt.sblur, sblur);
  opt.tblur = std::max(opt.tblur, tblur);
  const float st[6] = {s, t, dsdx, dtdx, dsdy, dtdy};
  return colorAt(e, thread, opt, st, false);
}

TexColor Textures::lookupReflection(Perthread* thread, int id, float s, float t, const Vec3f& dir,
                                    bool latLong, float sblur, float tblur) const {
  TexColor r;
  if (id < 0 || size_t(id) >= entries_.size()) return r;
  const Entry& e = entries_[size_t(id)];
  // uv' = s ⊙ (s, 1 − t) + o + turbulence, written in image space so that the defaults give
  // (s, t) bit for bit: s' = sx·s + ox, t' = 1 − v' = sy·t + (1 − sy − oy).
  const Vec3f turb = mtl::mapTexcoord(Vec3f(0.0f), Vec3f(1.0f), Vec3f(0.0f), e.turb, dir);
  float st[6] = {};  // a point lookup: the footprint is the blur
  st[0] = e.scale.x * s + e.offset.x + turb.x;
  st[1] = e.scale.y * t + (1.0f - e.scale.y - e.offset.y) - turb.y;
  if (e.clamp && !mtl::insideClampRegion(Vec3f(st[0], 1.0f - st[1], 0.0f))) return r;
  OIIO::TextureOpt opt = e.opt;
  // The poles (and a cube face's edges) are not periodic: a footprint crossing the top row of
  // a lat-long map blended in its bottom row, a spot of the nadir's colour at the zenith. (An
  // axis the options scale, move or perturb keeps tiling.)
  const bool tiledS = e.scale.x != 1 || e.offset.x != 0 || e.turb.x != 0;
  const bool tiledT = e.scale.y != 1 || e.offset.y != 0 || e.turb.y != 0;
  if (!tiledT) opt.twrap = OIIO::TextureOpt::WrapClamp;
  if (!latLong && !tiledS) opt.swrap = OIIO::TextureOpt::WrapClamp;
  // opt.swidth/twidth are 1/(1 + boost), or 0 with -blendu/-blendv off. At most the whole image.
  opt.sblur = std::max(opt.sblur, std::min(1.0f, sblur * std::fabs(e.scale.x) * opt.swidth));
  opt.tblur = std::max(opt.tblur, std::min(1.0f, tblur * std::fabs(e.scale.y) * opt.twidth));
  return colorAt(e, thread, opt, st, true);
}

TexScalar Textures::lookupScalar(Perthread* thread, int id, const TexCoord& tc,
                                 bool wantDerivatives) const {
  TexScalar r;
  if (id < 0 || size_t(id) >= entries_.size()) return r;
  const Entry& e = entries_[size_t(id)];
  r.value = e.notApplied;
  float st[6];
  if (!mapCoords(e, tc, st)) return r;
  OIIO::TextureOpt opt = e.opt;
  float px[16] = {}, ds[16] = {}, dt[16] = {};
  float v, dvds = 0, dvdt = 0;
  if (e.scalarCh == kNoChannel) return r;
  if (e.scalarCh >= 0) {
    if (!fetch(e, thread, opt, st, e.scalarCh, 1, px, wantDerivatives ? ds : nullptr,
               wantDerivatives ? dt : nullptr))
      return r;
    v = px[0];
    dvds = ds[0];
    dvdt = dt[0];
  } else {
    const int lo = std::min({e.chR, e.chG, e.chB}), hi = std::max({e.chR, e.chG, e.chB});
    if (!fetch(e, thread, opt, st, lo, hi - lo + 1, px, wantDerivatives ? ds : nullptr,
               wantDerivatives ? dt : nullptr))
      return r;
    auto lum = [&](const float* p) {
      return mtl::rawLuminance(p[e.chR - lo], p[e.chG - lo], p[e.chB - lo]);
    };
    v = lum(px);
    dvds = lum(ds);
    dvdt = lum(dt);
  }
  r.value = mtl::remapValue(v, e.mmBase, e.mmGain);
  if (wantDerivatives) {
    // value(u, v) = base + gain·tex(s(u), t(v)), s = sx·u + ox, t = 1 − (sy·v + oy).
    r.ddu = finiteOr0(e.mmGain * dvds * e.scale.x);
    r.ddv = finiteOr0(-e.mmGain * dvdt * e.scale.y);
  }
  r.applied = true;
  return r;
}

TexScalar Textures::lookupHeight(Perthread* thread, int id, const TexCoord& tc) const {
  TexScalar r;
  if (id < 0 || size_t(id) >= entries_.size()) return r;
  const Entry& e = entries_[size_t(id)];
  if (e.bm == 0.0f) {  // -bm 0: exactly no bump, and no lookup at all
    r.applied = true;
    return r;
  }
  r = lookupScalar(thread, id, tc, true);
  if (!r.applied) return TexScalar{};
  r.value *= e.bm;
  r.ddu *= e.bm;
  r.ddv *= e.bm;
  return r;
}

}  // namespace illum
