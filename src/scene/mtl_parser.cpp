#include "scene/mtl_parser.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <tuple>
#include <unordered_set>
#include <utility>

#include "core/mapped_file.h"
#include "scene/model.h"
#include "scene/spectral.h"
#include "scene/supported_range.h"
#include "scene/text_lexer.h"

namespace illum {
namespace {

// -texres caps the finest texture level at about this many texels across; any value above the
// largest image side illum converts (2^15) changes nothing, so 2^24 is far enough.
constexpr int kMaxTexres = 1 << 24;
// -s and -t components beyond ±1e4 are clamped: 10^4 repeats (or texture widths of noise) are
// far below a pixel already, and larger values overflow float in the lookup (s·uv times the
// image width), which gave NaN pixels. -mm base and gain beyond ±1e6 likewise (base + gain·v
// overflowed to Inf radiance).
constexpr float kMaxTextureTransform = 1e4f;
constexpr float kMaxMm = 1e6f;

bool isNumber(std::string_view t) {
  float v;
  return lex::parseFloat(t, v);
}

// A number as written, even one float cannot hold (nan, inf, 1e99): what -o -s -t take.
bool looksNumeric(std::string_view t) {
  float v;
  if (lex::parseFloat(t, v)) return true;
  if (t.size() > 1 && t[0] == '+' && t[1] != '-') t.remove_prefix(1);
  const auto r = fast_float::from_chars(t.data(), t.data() + t.size(), v);
  return !t.empty() && t[0] != '+' && r.ptr == t.data() + t.size() &&
         r.ec == std::errc::result_out_of_range;
}

int cubeFace(std::string_view type) {
  static const char* const kFaces[] = {"cube_top",  "cube_bottom", "cube_front",
                                       "cube_back", "cube_left",   "cube_right"};
  for (int i = 0; i < 6; ++i)
    if (type == kFaces[i]) return i;
  return -1;
}

class MtlParser {
 public:
  MtlParser(std::string_view text, std::string_view file, Diagnostics& d, uint32_t firstLine)
      : text_(lex::stripBom(text)), file_(file), diags_(d), firstLine_(firstLine) {}

  MtlLibrary run() {
    lib_.path = file_;
    const char* p = text_.data();
    const char* e = p + text_.size();
    uint32_t line = firstLine_;
    while (p < e) {
      uint32_t physical;
      bool unterminated;
      const char* le = lex::logicalLineEnd(p, e, physical, unterminated);
      stmt_ = p;
      line_ = line;
      if (unterminated) warnAt(le, "line continuation '\\' at end of file", "mtl-syntax");
      const char* q = p;
      std::string_view kw = lex::nextToken(q, le);
      if (const char* swallowed = lex::continuedCommentLine(p, le, physical))
        warnAt(swallowed, lex::kContinuedComment, "mtl-comment-continued");
      if (!kw.empty()) {
        lex::tokenize(q, le, args_);
        statement(kw);
      }
      line += physical;
      p = le < e ? le + 1 : e;
    }
    return std::move(lib_);
  }

 private:
  std::string_view text_;
  std::string file_;
  Diagnostics& diags_;
  MtlLibrary lib_;
  std::vector<std::string_view> args_;
  const char* stmt_ = nullptr;
  uint32_t firstLine_ = 1;
  uint32_t line_ = 0;
  MtlMaterial* cur_ = nullptr;
  MtlMaterial discard_;  // body of a duplicate/unnamed material: parsed, then dropped
  std::unordered_set<std::string> names_;

  // Where the last warning of this statement was: the next one, further along, is located
  // from there. lex::locate() from the statement's start for each made many warnings on one
  // long line quadratic (40,000 bad options on a 280 KB line: 14 s).
  struct Located {
    const char* stmt = nullptr;
    const char* at = nullptr;
    const char* lineStart = nullptr;
    uint32_t line = 0;
  } located_;

  void warnAt(const char* at, std::string msg, std::string_view category = "mtl-syntax") {
    if (!at) at = stmt_;
    Located& c = located_;
    if (c.stmt != stmt_ || at < c.at) {
      const lex::TextPos pos = lex::locate(text_.data(), stmt_, line_, stmt_);
      c = {stmt_, stmt_, stmt_ - (pos.column - 1), pos.line};
    }
    for (; c.at < at; ++c.at)
      if (*c.at == '\n') ++c.line, c.lineStart = c.at + 1;
    diags_.warn(file_, int(c.line), int(at - c.lineStart) + 1, std::move(msg), category);
  }
  const char* argPtr(size_t i) const { return i < args_.size() ? args_[i].data() : stmt_; }
  SourceLoc loc() const { return {0, line_}; }

  void statement(std::string_view kwRaw) {
    std::string kw = lex::toLower(kwRaw);  // §5.56: MTL keywords are case-insensitive
    if (kw == "newmtl") return newmtl();
    if (!cur_) {
      return warnAt(stmt_, fmt::format("'{}' before the first newmtl ignored", excerpt(kwRaw)),
                    "mtl-before-newmtl");
    }
    MtlMaterial& m = *cur_;
    if (kw == "ka") return color(m.Ka);
    if (kw == "kd") return color(m.Kd);
    if (kw == "ks") return color(m.Ks);
    if (kw == "tf" || kw == "kt") return color(m.Tf);
    if (kw == "ke") return color(m.Ke);
    if (kw == "illum") return illumModel(m);
    if (kw == "d") return dissolve(m);
    if (kw == "tr") return scalar(m.Tr, kwRaw, kUnit);
    if (kw == "ns") return scalar(m.Ns, kwRaw, kNonNegative);
    if (kw == "ni") return opticalDensity(m);
    if (kw == "sharpness") return scalar(m.sharpness, kwRaw, kSharpness);
    if (kw == "pr" || kw == "roughness") return scalar(m.Pr, kwRaw, kUnit);
    if (kw == "pm" || kw == "metallic") return scalar(m.Pm, kwRaw, kUnit);
    if (kw == "ps") return scalar(m.Ps, kwRaw, kUnit);
    if (kw == "pc") return scalar(m.Pc, kwRaw, kUnit);
    if (kw == "pcr") return scalar(m.Pcr, kwRaw, kUnit);
    if (kw == "aniso") return scalar(m.aniso, kwRaw, kUnit);
    if (kw == "anisor") return scalar(m.anisor, kwRaw);
    if (kw == "map_aat") {
      std::string v = args_.empty() ? std::string() : lex::toLower(args_[0]);
      if (v == "on" || v == "off")
        m.mapAat = v == "on";
      else
        warnAt(argPtr(0), "'map_aat' expects 'on'");
      return;
    }
    if (std::optional<TextureMap>* slot = mapSlot(m, kw)) return texture(*slot, kwRaw);
    if (kw == "refl" || kw == "map_refl") return reflection(m, kwRaw, kw == "refl");
    if (kw == "map_ao") {
      warnAt(stmt_, "'map_ao' (ambient occlusion) ignored (§4.8)", "mtl-ignored:map_ao");
      return keepRaw(m, kwRaw);
    }
    warnAt(stmt_, fmt::format("unknown statement '{}' kept, not used", excerpt(kwRaw)),
           "mtl-unknown:" + excerpt(kwRaw));
    keepRaw(m, kwRaw);
  }

  void keepRaw(MtlMaterial& m, std::string_view kw) {
    RawStatement r;
    r.keyword = std::string(kw);
    for (auto a : args_) r.args.emplace_back(a);
    r.loc = loc();
    m.otherStatements.push_back(std::move(r));
  }

  static std::optional<TextureMap>* mapSlot(MtlMaterial& m, const std::string& kw) {
    if (kw == "map_ka") return &m.map_Ka;
    if (kw == "map_kd") return &m.map_Kd;
    if (kw == "map_ks") return &m.map_Ks;
    if (kw == "map_ke") return &m.map_Ke;
    if (kw == "map_ns") return &m.map_Ns;
    if (kw == "map_d" || kw == "map_opacity") return &m.map_d;
    if (kw == "decal") return &m.decal;
    if (kw == "disp" || kw == "map_disp") return &m.disp;
    if (kw == "bump" || kw == "map_bump") return &m.bump;
    if (kw == "norm" || kw == "map_kn" || kw == "map_normal" || kw == "map_tangentspacenormal")
      return &m.norm;
    if (kw == "map_tr") return &m.map_Tr;
    if (kw == "map_pr" || kw == "map_roughness") return &m.map_Pr;
    if (kw == "map_pm" || kw == "map_metallic") return &m.map_Pm;
    if (kw == "map_ps") return &m.map_Ps;
    if (kw == "map_rma") return &m.map_RMA;
    if (kw == "map_orm") return &m.map_ORM;
    return nullptr;
  }

  void newmtl() {
    std::string name = lex::join(args_, 0, args_.size());  // trimmed rest of the line (§2.1)
    if (name.empty()) {
      warnAt(stmt_, "'newmtl' without a name: material ignored");
      discard_ = {};
      cur_ = &discard_;
      return;
    }
    if (!names_.insert(name).second) {
      warnAt(argPtr(0),
             fmt::format("duplicate material '{}': the first definition wins", excerpt(name)),
             "mtl-duplicate");
      discard_ = {};
      cur_ = &discard_;
      return;
    }
    MtlMaterial m;
    m.name = std::move(name);
    m.loc = loc();
    lib_.materials.push_back(std::move(m));
    cur_ = &lib_.materials.back();
  }

  // The range the interpretation takes a scalar in (shaders/mtl/illum_table.h clamps to it).
  struct Range {
    float lo, hi;
  };
  static constexpr Range kUnit{0, 1};
  static constexpr Range kNonNegative{0, INFINITY};
  static constexpr Range kSharpness{0, 1000};  // §2.5

  void scalar(std::optional<float>& out, std::string_view kw, std::optional<Range> range = {}) {
    readScalar(out, kw, range);
  }

  bool readScalar(std::optional<float>& out, std::string_view kw, std::optional<Range> range) {
    float v = 0;
    if (args_.empty() || !lex::parseFloat(args_[0], v) || !std::isfinite(v)) {
      // A number beyond float's range (1e39), inf or nan is a number, just not a usable one.
      const std::string token = args_.empty() ? std::string() : std::string(args_[0]);
      char* end = nullptr;
      const bool numeric = !token.empty() && (std::strtod(token.c_str(), &end), *end == '\0');
      warnAt(argPtr(0),
             numeric ? fmt::format("'{}' expects a finite number within float's range (about "
                                   "3.4e38), not '{}'; ignored",
                                   kw, excerpt(token))
                     : fmt::format("'{}' expects a number; ignored", kw));
      return false;
    }
    if (args_.size() > 1)
      warnAt(args_[1].data(), fmt::format("extra arguments to '{}' ignored", kw));
    out = v;  // as written (the lossless record); the warning says what is used
    if (range) warnOutside(v, *range, kw, args_[0].data());
    return true;
  }

  void warnOutside(float v, Range r, std::string_view kw, const char* at) {
    if (v >= r.lo && v <= r.hi) return;
    const std::string range =
        std::isinf(r.hi) ? "negative" : fmt::format("outside [{}, {}]", r.lo, r.hi);
    warnAt(at, fmt::format("'{}' {} is {}: {} used", kw, v, range, std::clamp(v, r.lo, r.hi)),
           "mtl-range");
  }

  // §2.3: an integer 0-10. §5 item 33: a float is rounded, a value out of range renders as 2.
  void illumModel(MtlMaterial& m) {
    if (!readScalar(m.illum, "illum", std::nullopt)) return;
    const float v = *m.illum;
    if (v < 0 || v > 10)
      warnAt(args_[0].data(), fmt::format("illum {} is outside 0-10: rendered as illum 2", v),
             "mtl-range");
    else if (v != std::round(v))
      warnAt(args_[0].data(),
             fmt::format("illum {} is not an integer: rounded to illum {}", v, std::lround(v)),
             "mtl-range");
  }

  // §2.5: 0.001-10; 0 (or less) is how exporters write "unset" (1, or 1.5 for glass).
  void opticalDensity(MtlMaterial& m) {
    if (!readScalar(m.Ni, "Ni", std::nullopt)) return;
    const float v = *m.Ni;
    if (v < 0)
      warnAt(args_[0].data(),
             fmt::format("'Ni' {} is negative: read as unset (1, or 1.5 for glass)", v),
             "mtl-range");
    else if (v > 0)
      warnOutside(v, {1e-3f, 10}, "Ni", args_[0].data());
  }

  void dissolve(MtlMaterial& m) {
    size_t i = 0;
    bool halo = false;
    if (!args_.empty() && lex::toLower(args_[0]) == "-halo") halo = true, i = 1;
    float v = 0;
    if (i >= args_.size() || !lex::parseFloat(args_[i], v) || !std::isfinite(v))
      return warnAt(argPtr(i), "'d' expects [-halo] factor; ignored");
    if (i + 1 < args_.size()) warnAt(args_[i + 1].data(), "extra arguments to 'd' ignored");
    m.d = v;
    m.dHalo = halo;
    warnOutside(v, kUnit, "d", args_[i].data());  // §2.4: 1 opaque, 0 transparent
  }

  // K r [g b] | K spectral file.rfl [factor] | K xyz x [y z] (§2.2)
  // Components above kMaxColorComponent are clamped to it with a warning: a Ke of 1e20 gave
  // samples beyond the film's limit (kRadianceLimit, 1.1e12) and, taking nearly every light
  // sample from the other lights, blacked out the whole image without a word.
  void color(std::optional<ColorValue>& out) {
    if (args_.empty()) return warnAt(stmt_, "colour statement without values; ignored");
    ColorValue c;
    c.loc = loc();
    std::string form = lex::toLower(args_[0]);
    if (form == "spectral") {
      size_t last = args_.size();
      float factor = 1.0f;
      if (last >= 3 && lex::parseFloat(args_[last - 1], factor)) {
        --last;
        const char* at = args_[last].data();
        if (!std::isfinite(factor))
          return warnAt(at, fmt::format("bad spectral factor '{}'; ignored", excerpt(args_[last])));
        if (factor < 0) {
          warnAt(at, "negative spectral factor clamped to 0");
          factor = 0;
        }
        if (factor > kMaxColorComponent) {
          warnAt(at, fmt::format("spectral factor {} outside the supported range (at most {:g}); "
                                 "clamped",
                                 factor, kMaxColorComponent));
          factor = kMaxColorComponent;
        }
      } else {
        factor = 1.0f;
      }
      if (last < 2) return warnAt(stmt_, "'spectral' without a file name; ignored");
      c.form = ColorValue::Form::Spectral;
      const auto file = lex::fileNames(lex::join(args_, 1, last), true);  // one name, §4.10
      c.spectralFile = file.empty() ? std::string() : file[0].name;
      c.factor = factor;
      out = std::move(c);
      return;
    }
    size_t first = 0;
    if (form == "xyz") {
      c.form = ColorValue::Form::Xyz;
      first = 1;
    }
    size_t n = args_.size() - first;
    float v[3] = {0, 0, 0};
    if (n != 1 && n != 3) {
      if (n < 3 ||
          !(isNumber(args_[first]) && isNumber(args_[first + 1]) && isNumber(args_[first + 2])))
        return warnAt(argPtr(first), "colour expects 1 or 3 numbers; ignored");
      warnAt(args_[first + 3].data(), "extra colour values ignored");
      n = 3;
    }
    for (size_t k = 0; k < n; ++k) {
      if (!lex::parseFloat(args_[first + k], v[k]) || !std::isfinite(v[k]))
        return warnAt(args_[first + k].data(),
                      fmt::format("bad number '{}' in colour; ignored", excerpt(args_[first + k])));
    }
    if (n == 1) v[1] = v[2] = v[0];
    c.written = {v[0], v[1], v[2]};
    Vec3f in = c.written;
    if (in.x < 0 || in.y < 0 || in.z < 0) {
      warnAt(argPtr(first), "negative colour component clamped to 0");
      in = max(in, Vec3f(0.0f));
    }
    if (maxComponent(in) > kMaxColorComponent) {
      warnAt(argPtr(first), fmt::format("colour component {} outside the supported range (at "
                                        "most {:g}); clamped",
                                        maxComponent(in), kMaxColorComponent));
      in = min(in, Vec3f(kMaxColorComponent));
    }
    if (c.form == ColorValue::Form::Xyz) {
      Vec3f rgb = xyzToLinearRec709(in);
      if (rgb.x < 0 || rgb.y < 0 || rgb.z < 0) {
        warnAt(argPtr(first), "xyz colour outside the Rec.709 gamut: negative RGB clamped to 0");
        rgb = max(rgb, Vec3f(0.0f));
      }
      c.rgb = min(rgb, Vec3f(kMaxColorComponent));  // (the matrix may lift a clamped value)
    } else {
      c.rgb = in;
    }
    out = std::move(c);
  }

  // `badType` is set when a -type was written with a value it cannot take.
  bool mapArgs(TextureMap& map, std::string_view kw, bool* badType = nullptr) {
    map.keyword = std::string(kw);
    map.loc = loc();
    return parseTextureArgs(args_, map, [&](std::string_view at, std::string msg) {
      if (badType && msg.starts_with("option -type ")) {
        *badType = true;
        msg += ": sphere assumed (§2.10)";
      }
      warnAt(at.empty() ? stmt_ : at.data(), fmt::format("{}: {}", kw, msg), "mtl-texture");
    });
  }

  void texture(std::optional<TextureMap>& slot, std::string_view kw) {
    TextureMap map;
    if (!mapArgs(map, kw)) return;
    if (!map.options.type.empty())
      warnAt(stmt_, fmt::format("'-type' only applies to refl; ignored for '{}'", kw),
             "mtl-texture");
    slot = std::move(map);  // aliases share the slot, last statement wins (§4.3)
  }

  void reflection(MtlMaterial& m, std::string_view kw, bool requireType) {
    TextureMap map;
    bool badType = false;  // warned already, with what is assumed
    if (!mapArgs(map, kw, &badType)) return;
    const std::string& type = map.options.type;
    const bool sphere = type.empty() || type == "sphere";
    if (sphere && type.empty() && requireType && !badType)
      warnAt(stmt_, "'refl' without -type: sphere assumed (§2.10)", "mtl-texture");
    // One sphere or one set of six faces per material (§2.10): a repeated map replaces the
    // earlier one, which is said (unless it names the same file), since the earlier file then
    // shows nowhere.
    std::optional<TextureMap>& slot = sphere ? m.reflSphere : m.reflCube[size_t(cubeFace(type))];
    if (slot && slot->file != map.file)
      warnAt(stmt_,
             fmt::format("a second 'refl -type {}' in material '{}' replaces the one at line {} "
                         "('{}'; §2.10: one map per sphere or cube face)",
                         sphere ? "sphere" : type, excerpt(m.name), slot->loc.line,
                         quotedPath(slot->file)),
             "mtl-texture");
    slot = std::move(map);
  }
};

}  // namespace

// How many tokens an option takes is the option's own (spec §2.7 option table, §5 item 71):
// one for -blendu -blendv -cc -clamp -bm -boost -texres -imfchan -type and -colorspace (§4.9),
// two for -mm, and one to three for -o -s -t. A fixed-count option takes its tokens whatever
// they are, so a bad value (`-clamp maybe`, `-bm nan`, `-type weird`) is warned about and
// dropped with its option, never glued onto the file name. -o -s -t take the tokens that look
// like numbers (nan, inf and 1e99 included), at most three; a fourth starts the file name, as
// the spec's `-o u [v [w]] filename` reads, with a warning. Two things are never an option's
// argument: a token that is itself an option (`-o -imfchan q`), and the statement's last token
// while no file name has been read, since a texture statement must name its file
// (`map_Kd -clamp tex.png`); that token is the file name even when it starts with '-'.
bool parseTextureArgs(const std::vector<std::string_view>& args, TextureMap& map,
                      const std::function<void(std::string_view at, std::string msg)>& warn) {
  TextureOptions& o = map.options;
  std::vector<std::string_view> name;
  size_t n = args.size();
  auto isOption = [](std::string_view t) {
    return t.size() >= 2 && t[0] == '-' && !looksNumeric(t);  // "-1e99" is a number
  };
  // Whether token i may be an option's argument (see above).
  auto available = [&](size_t i) {
    return i < n && !isOption(args[i]) && (i + 1 < n || !name.empty());
  };
  auto numberLike = [&](size_t i) { return available(i) && looksNumeric(args[i]); };
  auto number = [&](std::string_view t, float& v) {
    return lex::parseFloat(t, v) && std::isfinite(v);
  };
  // The statement's last token, when no file name came before it, names the file even if it
  // starts with '-' (`map_Kd -x.png`), unless it is an option's own name (`map_Kd -clamp`
  // still has no file).
  auto knownOption = [](const std::string& opt) {
    static constexpr std::string_view kNames[] = {
        "-blendu",  "-blendv", "-cc",         "-clamp", "-bm", "-boost", "-texres",
        "-imfchan", "-type",   "-colorspace", "-mm",    "-o",  "-s",     "-t"};
    return std::find(std::begin(kNames), std::end(kNames), opt) != std::end(kNames);
  };
  for (size_t i = 0; i < n;) {
    std::string_view t = args[i];
    if (!isOption(t) || (i + 1 == n && name.empty() && !knownOption(lex::toLower(t)))) {
      name.push_back(t);
      ++i;
      continue;
    }
    std::string opt = lex::toLower(t);
    ++i;
    auto given = [&] { o.given.emplace_back(t); };
    // The option's argument, or {} when it has none (a warning says the option is ignored).
    auto take = [&] { return available(i) ? args[i++] : std::string_view(); };
    if (opt == "-blendu" || opt == "-blendv" || opt == "-cc" || opt == "-clamp") {
      const std::string_view a = take();
      const std::string v = lex::toLower(a);
      if (v != "on" && v != "off") {
        warn(t, a.empty()
                    ? fmt::format("option {} expects on|off; ignored", t)
                    : fmt::format("option {} expects on|off, not '{}'; ignored", t, excerpt(a)));
        continue;
      }
      bool on = v == "on";
      (opt == "-blendu"   ? o.blendu
       : opt == "-blendv" ? o.blendv
       : opt == "-cc"     ? o.colorCorrection
                          : o.clamp) = on;
      given();
    } else if (opt == "-bm" || opt == "-boost" || opt == "-texres") {
      const std::string_view a = take();
      float v;
      if (!number(a, v)) {
        warn(t, a.empty()
                    ? fmt::format("option {} expects a number; ignored", t)
                    : fmt::format("option {} expects a number, not '{}'; ignored", t, excerpt(a)));
        continue;
      }
      if (opt == "-bm")
        o.bumpMultiplier = v;
      else if (opt == "-boost") {
        if (v < 0) {  // §2.7: "value" >= 0
          warn(a, fmt::format("option -boost {} is negative: 0 used", v));
          v = 0;
        }
        o.boost = v;
      } else if (v >= 1 && v <= float(kMaxTexres) && v == std::floor(v))
        o.texres = int(v);  // in int's range (a larger value was undefined behaviour here)
      else {
        warn(t, fmt::format("option -texres expects a positive integer up to {}; ignored",
                            kMaxTexres));
        continue;
      }
      given();
    } else if (opt == "-mm") {
      const std::string_view a = take();
      const std::string_view b = a.empty() ? std::string_view() : take();
      float base, gain;
      if (!number(a, base) || !number(b, gain)) {
        warn(t, "option -mm expects base gain; ignored");
        continue;
      }
      for (auto [v, at, what] : {std::tuple{&base, a, "base"}, std::tuple{&gain, b, "gain"}})
        if (std::fabs(*v) > kMaxMm) {
          const float used = std::copysign(kMaxMm, *v);
          warn(at, fmt::format("option -mm {} {} is outside ±{}: {} used", what, *v, kMaxMm, used));
          *v = used;
        }
      o.mmBase = base;
      o.mmGain = gain;
      given();
    } else if (opt == "-o" || opt == "-s" || opt == "-t") {
      // 1-3 numbers, consumed while they look like numbers; missing ones take the default
      // (§2.7, §5.42)
      Vec3f v = opt == "-s" ? Vec3f(1.0f) : Vec3f(0.0f);
      int k = 0;
      std::string_view bad;
      for (; k < 3 && numberLike(i); ++i, ++k)
        if (!number(args[i], v[k]) && bad.empty()) bad = args[i];
      if (k == 3 && i < n && looksNumeric(args[i]))
        warn(args[i], fmt::format("option {} takes at most 3 numbers: '{}' starts the file name", t,
                                  excerpt(args[i])));
      if (k == 0 || !bad.empty()) {
        warn(t, bad.empty() ? fmt::format("option {} expects 1 to 3 numbers; ignored", t)
                            : fmt::format("option {} expects 1 to 3 numbers, not '{}'; ignored", t,
                                          excerpt(bad)));
        continue;
      }
      for (int c = 0; c < k; ++c) {
        const std::string_view at = args[i - size_t(k - c)];
        if (opt != "-o" && std::fabs(v[c]) > kMaxTextureTransform) {
          // -o has no limit: a tiled map's offset is taken modulo 1 (textures.cpp), exactly
          const float used = std::copysign(kMaxTextureTransform, v[c]);
          warn(at, fmt::format("option {} {} is outside ±{}: {} used", t, v[c],
                               kMaxTextureTransform, used));
          v[c] = used;
        } else if (opt == "-s" && c < 2 && v[c] == 0) {  // w is unused by images (spec ex. 15)
          warn(at, fmt::format("option {} {} of 0 makes the map one value: 1 used", t,
                               c == 0 ? "u" : "v"));
          v[c] = 1;
        }
      }
      (opt == "-o" ? o.offset : opt == "-s" ? o.scale : o.turbulence) = v;
      given();
    } else if (opt == "-imfchan") {
      const std::string_view v = take();
      if (v.size() != 1 || std::string_view("rgbmlz").find(v[0]) == std::string_view::npos) {
        warn(v.empty() ? t : v, "option -imfchan expects r|g|b|m|l|z; ignored");
        continue;
      }
      o.imfchan = v[0];
      given();
    } else if (opt == "-type") {
      const std::string_view a = take();
      const std::string v = lex::toLower(a);
      if (v != "sphere" && cubeFace(v) < 0) {
        warn(a.empty() ? t : a,
             "option -type expects sphere|cube_top|cube_bottom|cube_front|"
             "cube_back|cube_left|cube_right; ignored");
        continue;
      }
      o.type = v;
      given();
    } else if (opt == "-colorspace") {
      const std::string_view a = take();
      if (a.empty()) {
        warn(t, "option -colorspace expects a name; ignored");
        continue;
      }
      o.colorspace = std::string(a);
      given();
    } else {
      warn(t, fmt::format("unknown texture option '{}' ignored", excerpt(t)));
    }
  }
  // The rest of the statement is one file name (§4.10).
  const std::vector<lex::FileName> file = lex::fileNames(lex::join(name, 0, name.size()), true);
  map.file = file.empty() ? std::string() : file[0].name;
  if (map.file.empty()) {
    warn({}, "texture statement without a file name; ignored");
    return false;
  }
  return true;
}

MtlLibrary parseMtlText(std::string_view text, std::string_view fileName, Diagnostics& diagnostics,
                        uint32_t firstLine) {
  Diagnostics local;
  MtlLibrary lib = MtlParser(text, fileName, local, firstLine).run();
  keepOrReplace(diagnostics, local, !lib.materials.empty(), fileName,
                "not an MTL library: it defines no material (no 'newmtl')", "mtl-not-mtl");
  return lib;
}

MtlLibrary parseMtlFile(const std::filesystem::path& path, Diagnostics& diagnostics) {
  // Only regular files: opening a FIFO would block until someone writes to it.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw LoadError(
        fmt::format("cannot read MTL file '{}': {}", path.string(),
                    std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
  MappedFile file;
  if (file.open(path) != MappedFile::Status::Ok)
    throw LoadError(fmt::format("cannot read MTL file '{}'", path.string()));
  return parseMtlText(file.text(), path.string(), diagnostics);
}

void forEachTextureMap(MtlMaterial& m, const std::function<void(TextureMap&)>& f) {
  for (std::optional<TextureMap>* t :
       {&m.map_Ka, &m.map_Kd, &m.map_Ks, &m.map_Ke, &m.map_Ns, &m.map_d, &m.decal, &m.disp, &m.bump,
        &m.norm, &m.reflSphere, &m.map_Pr, &m.map_Pm, &m.map_Ps, &m.map_RMA, &m.map_ORM, &m.map_Tr})
    if (*t) f(**t);
  for (auto& t : m.reflCube)
    if (t) f(*t);
}

void resolveSpectralColors(MtlLibrary& library,
                           const std::function<SpectralFile(const std::string&)>& find,
                           Diagnostics& diagnostics) {
  // By name as written: where it is and its curve (read once, however many colours use it).
  struct Resolved {
    SpectralFile where;
    SpectralCurve curve;
    bool warned = false;  // the grey fallback's warning was given
  };
  std::map<std::string, Resolved> files;
  for (MtlMaterial& m : library.materials) {
    for (std::optional<ColorValue>* c : {&m.Ka, &m.Kd, &m.Ks, &m.Tf, &m.Ke}) {
      if (!*c || (*c)->form != ColorValue::Form::Spectral) continue;
      ColorValue& v = **c;
      auto [it, first] = files.try_emplace(v.spectralFile);
      Resolved& r = it->second;
      if (first) {
        r.where = find(v.spectralFile);
        if (!r.where.path.empty()) {
          if (std::optional<SpectralCurve> curve = parseRflFile(r.where.path, diagnostics))
            r.curve = std::move(*curve);
          else
            r.where = {"", "cannot be read"};
        }
      }
      v.spectralPath = r.where.path;
      if (r.curve.empty()) {
        if (!std::exchange(r.warned, true))
          diagnostics.warn(
              library.path, int(v.loc.line), 0,
              fmt::format("spectral file '{}' {}: grey {} used", quotedPath(v.spectralFile),
                          r.where.path.empty() ? r.where.why : "has no usable samples", v.factor),
              "mtl-spectral-missing");
        v.rgb = Vec3f(std::max(v.factor, 0.0f));
        continue;
      }
      Vec3f xyz = spectrumToXyz(r.curve, v.factor);
      Vec3f rgb = xyzToLinearRec709(xyz);
      if (!(std::isfinite(rgb.x) && std::isfinite(rgb.y) && std::isfinite(rgb.z)) ||
          maxComponent(rgb) > kMaxColorComponent) {
        diagnostics.warn(library.path, int(v.loc.line), 0,
                         fmt::format("spectrum '{}' times {} is outside the supported range (at "
                                     "most {:g} per component); clamped",
                                     quotedPath(v.spectralFile), v.factor, kMaxColorComponent),
                         "mtl-colour-range");
        for (int k = 0; k < 3; ++k)
          rgb[k] = std::isnan(rgb[k]) ? 0.0f : std::min(rgb[k], kMaxColorComponent);
      }
      if (rgb.x < 0 || rgb.y < 0 || rgb.z < 0) {
        diagnostics.warn(library.path, int(v.loc.line), 0,
                         fmt::format("spectrum '{}' is outside the Rec.709 gamut: negative RGB "
                                     "clamped to 0",
                                     quotedPath(v.spectralFile)),
                         "mtl-gamut");
        rgb = max(rgb, Vec3f(0.0f));
      }
      v.rgb = rgb;
    }
  }
}

}  // namespace illum
