#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "core/mapped_file.h"
#include "mtl/policy.h"
#include "scene/auto_view.h"
#include "scene/scene_description.h"

namespace illum {
namespace {

namespace fs = std::filesystem;

struct Reader {
  std::string file;  // for messages

  [[noreturn]] void fail(const toml::node* node, const std::string& message) const {
    if (node && node->source().begin.line > 0)
      throw SceneFileError(fmt::format("{}:{}: {}", file, node->source().begin.line, message));
    throw SceneFileError(fmt::format("{}: {}", file, message));
  }

  void rejectUnknown(const toml::table& table, std::string_view section,
                     std::initializer_list<std::string_view> known) const {
    for (auto&& [key, node] : table) {
      if (std::find(known.begin(), known.end(), key.str()) == known.end()) {
        std::string list;
        for (auto k : known) list += (list.empty() ? "" : ", ") + std::string(k);
        fail(&node, fmt::format("unknown key '{}{}{}' (known: {})", section,
                                section.empty() ? "" : ".", key.str(), list));
      }
    }
  }

  double number(const toml::node& node, std::string_view name) const {
    if (auto v = node.value<double>()) {
      if (!std::isfinite(*v)) fail(&node, fmt::format("'{}' must be a finite number", name));
      return *v;
    }
    fail(&node, fmt::format("'{}' must be a number", name));
  }

  int integer(const toml::node& node, std::string_view name, int64_t lo, int64_t hi) const {
    // Integer nodes only: value<int64_t>() of a float node converts it, which is undefined
    // behaviour beyond int64's range (`width = 4e40`; found by fuzz_scene_file).
    if (!node.is_integer()) fail(&node, fmt::format("'{}' must be an integer", name));
    const int64_t v = node.as_integer()->get();
    if (v < lo || v > hi)
      fail(&node, fmt::format("'{}' = {} is out of range [{}, {}]", name, v, lo, hi));
    return int(v);
  }

  std::string string(const toml::node& node, std::string_view name) const {
    if (auto v = node.value<std::string>()) return *v;
    fail(&node, fmt::format("'{}' must be a string", name));
  }

  // Where `node` was written; unknown (empty) for values from --set or a bare OBJ's defaults,
  // which have no line.
  KeyLocation locate(const toml::node& node) const {
    const int line = int(node.source().begin.line);
    return line > 0 ? KeyLocation{file, line} : KeyLocation{};
  }

  // A file name: a non-empty string ("" would otherwise fall back to a default silently).
  std::string fileName(const toml::node& node, std::string_view name) const {
    std::string v = string(node, name);
    if (v.empty()) fail(&node, fmt::format("'{}' is empty: give a file name", name));
    return v;
  }

  bool boolean(const toml::node& node, std::string_view name) const {
    if (auto v = node.value<bool>()) return *v;
    fail(&node, fmt::format("'{}' must be true or false", name));
  }

  Vec3f vec3(const toml::node& node, std::string_view name) const {
    const toml::array* a = node.as_array();
    if (!a || a->size() != 3)
      fail(&node, fmt::format("'{}' must be an array of three numbers", name));
    Vec3f out;
    for (int i = 0; i < 3; ++i) out[i] = float(number(*a->get(size_t(i)), name));
    return out;
  }

  const toml::table& table(const toml::node& node, std::string_view name) const {
    if (auto t = node.as_table()) return *t;
    fail(&node, fmt::format("'{}' must be a table", name));
  }
};

bool parseAxis(const std::string& name, Vec3f& out) {
  const bool negative = !name.empty() && name[0] == '-';
  const std::string axis = negative ? name.substr(1) : name;
  const float s = negative ? -1.0f : 1.0f;
  if (axis == "x" || axis == "X")
    out = Vec3f(s, 0, 0);
  else if (axis == "y" || axis == "Y")
    out = Vec3f(0, s, 0);
  else if (axis == "z" || axis == "Z")
    out = Vec3f(0, 0, s);
  else
    return false;
  return true;
}

fs::path resolve(const fs::path& base, const std::string& p) {
  fs::path path(p);
  return path.is_absolute() || base.empty() ? path : base / path;
}

void readCamera(const Reader& r, const toml::table& t, CameraDesc& c) {
  r.rejectUnknown(t, "camera", {"type", "from", "to", "up", "fov", "height", "view"});
  if (auto n = t.get("type")) {
    c.type = r.string(*n, "camera.type");
    if (c.type != "perspective" && c.type != "orthographic")
      r.fail(n, fmt::format("camera.type must be \"perspective\" or \"orthographic\", not \"{}\"",
                            c.type));
  }
  if (auto n = t.get("from")) c.from = r.vec3(*n, "camera.from");
  if (auto n = t.get("to")) c.to = r.vec3(*n, "camera.to");
  if (auto n = t.get("up")) {
    // A vector, or an axis name: "x", "y", "z", "-x", "-y", "-z".
    if (auto axis = n->value<std::string>()) {
      if (!parseAxis(*axis, c.up))
        r.fail(n,
               fmt::format("camera.up = \"{}\": expected x, y, z, -x, -y, -z or a vector", *axis));
    } else {
      c.up = r.vec3(*n, "camera.up");
    }
    c.upGiven = true;
  }
  if (auto n = t.get("view")) {
    c.view = r.string(*n, "camera.view");
    if (!isAutoView(c.view))
      r.fail(n, fmt::format("camera.view = \"{}\": expected three-quarter, front, back, left, "
                            "right, top or bottom",
                            c.view));
  }
  if (auto n = t.get("fov")) {
    c.fov = float(r.number(*n, "camera.fov"));
    if (!(c.fov > 0 && c.fov < 180)) r.fail(n, "camera.fov must be in (0, 180) degrees");
  }
  if (auto n = t.get("height")) {
    c.height = float(r.number(*n, "camera.height"));
    if (!(*c.height > 0)) r.fail(n, "camera.height must be > 0");
  }
  if (c.from && c.to && length(*c.to - *c.from) == 0)
    r.fail(t.get("to"), "camera.from and camera.to must differ");
  if (length(c.up) == 0) r.fail(t.get("up"), "camera.up must not be zero");
  if (c.from && t.get("view"))
    r.fail(t.get("view"),
           "camera.view chooses an automatic camera, and camera.from places this one: give one");
  // An up along the view direction leaves the image's rotation undefined.
  if (c.from && c.to && c.upGiven &&
      length(cross(normalize(*c.to - *c.from), normalize(c.up))) < 1e-6f)
    r.fail(t.get("up"),
           "camera.up is parallel to the view direction (camera.from to camera.to): "
           "give an up across it");
}

void readRender(const Reader& r, const toml::table& t, RenderDesc& d) {
  r.rejectUnknown(
      t, "render",
      {"width", "height", "spp", "max_depth", "seed", "threads", "sampler", "policy", "ambient"});
  // Limits keep a typo from asking for terabytes: 32768^2 RGBA float is 16 GiB.
  if (auto n = t.get("width")) d.width = r.integer(*n, "render.width", 1, 32768);
  if (auto n = t.get("height")) d.height = r.integer(*n, "render.height", 1, 32768);
  if (auto n = t.get("spp")) d.spp = r.integer(*n, "render.spp", 1, 1 << 24);
  if (auto n = t.get("max_depth")) d.maxDepth = r.integer(*n, "render.max_depth", 1, 1024);
  if (auto n = t.get("seed")) d.seed = uint32_t(r.integer(*n, "render.seed", 0, 0xffffffffll));
  if (auto n = t.get("threads")) d.threads = r.integer(*n, "render.threads", 0, 4096);
  if (auto n = t.get("sampler")) {
    d.sampler = r.string(*n, "render.sampler");
    if (d.sampler != "sobol" && d.sampler != "independent")
      r.fail(n, fmt::format("render.sampler = \"{}\": expected \"sobol\" or \"independent\"",
                            d.sampler));
  }
  if (auto n = t.get("policy")) {
    d.policy = r.string(*n, "render.policy");
    if (!parsePolicy(d.policy))
      r.fail(n, "render.policy must be physical, classic or blender, not '" + d.policy + "'");
  }
  if (auto n = t.get("ambient")) {
    d.ambient = n->is_number() ? Vec3f(float(r.number(*n, "render.ambient")))
                               : r.vec3(*n, "render.ambient");
    if (minComponent(d.ambient) < 0) r.fail(n, "render.ambient must not be negative");
  }
  // The film holds 68 bytes or more per pixel: 2^27 pixels is 9 GiB, far above any real frame.
  if (int64_t(d.width) * d.height > (int64_t(1) << 27))
    r.fail(&t, fmt::format("render.width x render.height = {} x {} is too many pixels (at most "
                           "134217728)",
                           d.width, d.height));
}

void readEnvironment(const Reader& r, const toml::table& t, const fs::path& base,
                     EnvironmentDesc& e) {
  r.rejectUnknown(t, "environment", {"color", "map", "intensity", "rotation"});
  e.given = true;
  if (auto n = t.get("color")) {
    e.color = r.vec3(*n, "environment.color");
    if (minComponent(*e.color) < 0) r.fail(n, "environment.color must not be negative");
  }
  if (auto n = t.get("map")) {
    e.map = resolve(base, r.fileName(*n, "environment.map"));
    e.mapAt = r.locate(*n);
  }
  if (auto n = t.get("intensity")) {
    e.intensity = float(r.number(*n, "environment.intensity"));
    if (e.intensity < 0) r.fail(n, "environment.intensity must be >= 0");
  }
  if (auto n = t.get("rotation")) e.rotation = float(r.number(*n, "environment.rotation"));
  if (e.color && !e.map.empty()) r.fail(&t, "environment: give either 'color' or 'map', not both");
}

LightDesc readLight(const Reader& r, const toml::table& t, int index) {
  LightDesc l;
  l.index = index;
  const std::string prefix = fmt::format("light[{}]", index);
  auto typeNode = t.get("type");
  if (!typeNode) r.fail(&t, prefix + ": missing 'type' (point, spot, directional, sphere, quad)");
  std::string type = r.string(*typeNode, prefix + ".type");
  if (type == "point") {
    l.type = LightType::Point;
    r.rejectUnknown(t, prefix, {"type", "position", "color", "intensity"});
  } else if (type == "spot") {
    l.type = LightType::Spot;
    r.rejectUnknown(t, prefix,
                    {"type", "position", "direction", "to", "cone_angle", "cone_falloff", "color",
                     "intensity"});
  } else if (type == "directional") {
    l.type = LightType::Directional;
    r.rejectUnknown(t, prefix, {"type", "direction", "color", "intensity"});
  } else if (type == "sphere") {
    l.type = LightType::Sphere;
    r.rejectUnknown(t, prefix, {"type", "position", "radius", "color", "intensity"});
  } else if (type == "quad") {
    l.type = LightType::Quad;
    r.rejectUnknown(t, prefix,
                    {"type", "corner", "edge1", "edge2", "two_sided", "color", "intensity"});
  } else {
    r.fail(typeNode, fmt::format("{}.type \"{}\" is not one of point, spot, directional, "
                                 "sphere, quad",
                                 prefix, type));
  }
  if (auto n = t.get("color")) l.color = r.vec3(*n, prefix + ".color");
  if (minComponent(l.color) < 0) r.fail(t.get("color"), prefix + ".color must not be negative");
  if (auto n = t.get("intensity")) l.intensity = float(r.number(*n, prefix + ".intensity"));
  if (l.intensity < 0) r.fail(t.get("intensity"), prefix + ".intensity must be >= 0");
  if (auto n = t.get("position")) l.position = r.vec3(*n, prefix + ".position");
  if (auto n = t.get("direction")) l.direction = r.vec3(*n, prefix + ".direction");
  if (auto n = t.get("to")) l.direction = r.vec3(*n, prefix + ".to") - l.position;
  // (Errors at the line of the key that gave the value, else at the light's table.)
  auto at = [&](const char* a, const char* b) -> const toml::node* {
    if (const toml::node* n = t.get(a)) return n;
    if (const toml::node* n = t.get(b)) return n;
    return &t;
  };
  if ((l.type == LightType::Spot || l.type == LightType::Directional) && length(l.direction) == 0)
    r.fail(at("to", "direction"), prefix + ": direction must not be zero");
  l.direction = normalize(l.direction);
  if (auto n = t.get("cone_angle")) {
    l.coneAngle = float(r.number(*n, prefix + ".cone_angle"));
    if (!(l.coneAngle > 0 && l.coneAngle <= 180))
      r.fail(n, prefix + ".cone_angle must be in (0, 180] degrees");
  }
  if (auto n = t.get("cone_falloff")) {
    l.coneFalloff = float(r.number(*n, prefix + ".cone_falloff"));
    if (l.coneFalloff < 0) r.fail(n, prefix + ".cone_falloff must be >= 0");
  }
  l.coneFalloff = std::min(l.coneFalloff, l.coneAngle);
  if (auto n = t.get("radius")) {
    l.radius = float(r.number(*n, prefix + ".radius"));
    if (!(l.radius > 0)) r.fail(n, prefix + ".radius must be > 0");
  }
  if (auto n = t.get("corner")) l.corner = r.vec3(*n, prefix + ".corner");
  if (auto n = t.get("edge1")) l.edge1 = r.vec3(*n, prefix + ".edge1");
  if (auto n = t.get("edge2")) l.edge2 = r.vec3(*n, prefix + ".edge2");
  if (l.type == LightType::Quad && length(cross(l.edge1, l.edge2)) == 0)
    r.fail(at("edge2", "edge1"), prefix + ": edge1 and edge2 must span a non-zero area");
  if (auto n = t.get("two_sided")) l.twoSided = r.boolean(*n, prefix + ".two_sided");
  return l;
}

// Applies "a.b.c=value". Array elements are addressed by number: "light.0.intensity=5".
void applyOverride(toml::table& root, const std::string& assignment) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw OverrideError(fmt::format("--set '{}': expected key=value", assignment));
  std::string key = assignment.substr(0, eq);
  std::string text = assignment.substr(eq + 1);

  toml::node_view<toml::node> parsedValue;
  toml::table holder;
  try {
    holder = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    holder = toml::table{};
    holder.insert("v", text);  // bare words are strings: --set output.file=out.exr
  }

  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string part; std::getline(ss, part, '.');) {
    if (part.empty()) throw OverrideError(fmt::format("--set '{}': empty key part", assignment));
    parts.push_back(part);
  }

  toml::node* current = &root;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    const std::string& part = parts[i];
    if (auto* table = current->as_table()) {
      toml::node* next = table->get(part);
      if (!next) {
        // [[light]] is an array of tables; anything else new becomes a table.
        bool nextIsIndex = std::all_of(parts[i + 1].begin(), parts[i + 1].end(), ::isdigit);
        if (nextIsIndex)
          table->insert(part, toml::array{});
        else
          table->insert(part, toml::table{});
        next = table->get(part);
      }
      current = next;
    } else if (auto* array = current->as_array()) {
      size_t index = 0;
      const auto [end, error] = std::from_chars(part.data(), part.data() + part.size(), index);
      if (part.empty() || error == std::errc::invalid_argument || end != part.data() + part.size())
        throw OverrideError(
            fmt::format("--set '{}': '{}' must be an array index", assignment, part));
      // An index beyond size_t is past the end too (std::stoul threw out_of_range here).
      if (error == std::errc::result_out_of_range) index = std::numeric_limits<size_t>::max();
      if (index > array->size())
        throw OverrideError(fmt::format("--set '{}': index {} is past the end ({} entries)",
                                        assignment, part, array->size()));
      if (index == array->size()) array->push_back(toml::table{});
      current = array->get(index);
    } else {
      throw OverrideError(fmt::format("--set '{}': '{}' is not a table", assignment, part));
    }
  }
  auto* target = current->as_table();
  if (!target)
    throw OverrideError(
        fmt::format("--set '{}': parent of '{}' is not a table", assignment, parts.back()));
  target->insert_or_assign(parts.back(), *holder.get("v"));
}

}  // namespace

SceneDescription loadSceneDescription(const fs::path& path,
                                      const std::vector<std::string>& overrides) {
  SceneDescription desc;
  toml::table root;
  fs::path base;
  Reader reader;
  reader.file = path.string();

  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  if (ext == ".obj") {
    root.insert("obj", path.string());
  } else {
    std::error_code ec;
    if (std::string why = notReadableFileWhy(path); !why.empty())
      throw SceneFileError(fmt::format("{}: cannot open scene file: {}", path.string(), why));
    try {
      root = toml::parse_file(path.string());
    } catch (const toml::parse_error& e) {
      // Another kind of file given as the scene (an .mtl, a .ply) reads as broken TOML: say so.
      const std::string hint = ext == ".toml"
                                   ? std::string()
                                   : fmt::format(
                                         " (a '{}' file is neither a scene file (.toml) nor an OBJ "
                                         "(.obj){})",
                                         ext,
                                         ext == ".mtl" ? "; `illum lookdev` shows an MTL "
                                                         "library's materials"
                                                       : "");
      throw SceneFileError(fmt::format("{}:{}:{}: {}{}", path.string(), e.source().begin.line,
                                       e.source().begin.column, e.description(), hint));
    }
    desc.sceneFile = path;
    base = path.parent_path();
  }
  for (const auto& o : overrides) applyOverride(root, o);

  reader.rejectUnknown(root, "",
                       {"obj", "camera", "render", "environment", "light", "output", "lookdev"});
  if (auto n = root.get("lookdev")) {
    const toml::table& t = reader.table(*n, "lookdev");
    reader.rejectUnknown(t, "lookdev", {"material", "ball", "ground", "closeup", "check"});
    LookdevDesc& l = desc.lookdev;
    l.given = true;
    auto m = t.get("material");
    if (!m) reader.fail(&t, "lookdev: missing 'material' (\"lib.mtl:name\")");
    const std::string spec = reader.string(*m, "lookdev.material");
    // The library ends at the first ".mtl:", so that material names may hold ':' (Maya's
    // namespaces, "char:skin"); a library named otherwise ends at the last ':'.
    size_t colon = std::string::npos;
    for (size_t i = spec.find(':'); i != std::string::npos; i = spec.find(':', i + 1))
      if (i >= 4 && std::equal(spec.begin() + std::ptrdiff_t(i - 4),
                               spec.begin() + std::ptrdiff_t(i), ".mtl", [](char a, char b) {
                                 return std::tolower(static_cast<unsigned char>(a)) == b;
                               })) {
        colon = i;
        break;
      }
    if (colon == std::string::npos) colon = spec.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == spec.size())
      reader.fail(m, "lookdev.material must be \"lib.mtl:name\"");
    l.library = resolve(base, spec.substr(0, colon));
    l.material = spec.substr(colon + 1);
    l.materialAt = m->source().begin.line > 0
                       ? fmt::format("{}:{}", reader.file, m->source().begin.line)
                       : reader.file;
    if (auto b = t.get("ball")) {
      l.ball = reader.string(*b, "lookdev.ball");
      if (l.ball != "shaderball" && l.ball != "sphere" && l.ball != "cube" && l.ball != "plane")
        reader.fail(b, "lookdev.ball must be shaderball, sphere, cube or plane");
    }
    if (auto b = t.get("ground")) l.ground = reader.boolean(*b, "lookdev.ground");
    if (auto b = t.get("closeup")) l.closeup = reader.boolean(*b, "lookdev.closeup");
    if (auto b = t.get("check")) l.check = reader.boolean(*b, "lookdev.check");
    if (root.get("obj")) reader.fail(n, "give either 'obj' or [lookdev], not both");
    if (auto lights = root.get("light"))
      reader.fail(lights, "[lookdev] scenes take no [[light]]: the environment lights them");
    // The stage frames its ball itself (lookdev.closeup for the top): a camera would be ignored.
    if (auto camera = root.get("camera"))
      reader.fail(camera,
                  "[lookdev] scenes take no [camera]: the stage frames the ball "
                  "(lookdev.closeup frames its top)");
    if (auto environment = root.get("environment"))
      if (const toml::table* e = environment->as_table(); e && e->get("color"))
        reader.fail(e->get("color"),
                    "[lookdev] takes an [environment] map (or none: the studio), not a colour");
    desc.objPath = l.library;  // what is hashed and named as the input
  } else {
    auto objNode = root.get("obj");
    if (!objNode) reader.fail(nullptr, "missing 'obj' (the OBJ file to render)");
    desc.objPath = resolve(base, reader.fileName(*objNode, "obj"));
    desc.objAt = reader.locate(*objNode);
  }

  if (auto n = root.get("camera")) readCamera(reader, reader.table(*n, "camera"), desc.camera);
  if (auto n = root.get("render")) readRender(reader, reader.table(*n, "render"), desc.render);
  if (auto n = root.get("environment"))
    readEnvironment(reader, reader.table(*n, "environment"), base, desc.environment);
  if (auto n = root.get("light")) {
    const toml::array* lights = n->as_array();
    if (!lights) reader.fail(n, "'light' must be an array of tables ([[light]])");
    for (size_t i = 0; i < lights->size(); ++i)
      desc.lights.push_back(readLight(reader, reader.table(*lights->get(i), "light"), int(i)));
  }
  if (auto n = root.get("output")) {
    const toml::table& t = reader.table(*n, "output");
    reader.rejectUnknown(t, "output", {"file", "preview", "aovs"});
    if (auto f = t.get("file"))
      desc.output.file = resolve(base, reader.fileName(*f, "output.file"));
    if (auto f = t.get("preview"))
      desc.output.preview = resolve(base, reader.fileName(*f, "output.preview"));
    if (auto f = t.get("aovs")) {
      const toml::array* a = f->as_array();
      if (!a)
        reader.fail(f, "'output.aovs' must be an array of strings, e.g. [\"albedo\", \"normal\"]");
      for (size_t i = 0; i < a->size(); ++i)
        desc.output.aovs.push_back(reader.string(*a->get(i), "output.aovs"));
      desc.output.aovsAt = reader.locate(*f);
    }
  }
  return desc;
}

}  // namespace illum
