#include <fmt/format.h>

#include <cstdlib>
#include <iostream>
#include <map>
#include <set>

#include "app/cli.h"
#include "app/commands.h"
#include "app/json_stderr.h"
#include "app/output_checks.h"
#include "app/read_roots.h"
#include "app/scene_setup.h"
#include "core/version.h"
#include "scene/mtl_parser.h"

namespace illum {

namespace {

std::string optionsText(const TextureOptions& o) {
  auto v3 = [](const Vec3f& v) { return fmt::format("{:g} {:g} {:g}", v.x, v.y, v.z); };
  auto onOff = [](bool b) { return b ? "on" : "off"; };
  std::string s;
  for (const auto& g : o.given) {
    // Each option with its value; appended piecewise (GCC 12 reports false -Wrestrict
    // overlaps for `" " + std::string` here).
    std::string value;
    if (g == "-o")
      value = v3(o.offset);
    else if (g == "-s")
      value = v3(o.scale);
    else if (g == "-t")
      value = v3(o.turbulence);
    else if (g == "-mm")
      value = fmt::format("{:g} {:g}", o.mmBase, o.mmGain);
    else if (g == "-bm")
      value = fmt::format("{:g}", o.bumpMultiplier);
    else if (g == "-boost")
      value = fmt::format("{:g}", o.boost);
    else if (g == "-clamp")
      value = onOff(o.clamp);
    else if (g == "-blendu")
      value = onOff(o.blendu);
    else if (g == "-blendv")
      value = onOff(o.blendv);
    else if (g == "-cc")
      value = onOff(o.colorCorrection);
    else if (g == "-imfchan" && o.imfchan)
      value = std::string(1, o.imfchan);
    else if (g == "-texres")
      value = fmt::format("{}", o.texres);
    else if (g == "-type")
      value = o.type;
    else if (g == "-colorspace")
      value = o.colorspace;
    s += fmt::format("{}{}{}{}", s.empty() ? "" : " ", g, value.empty() ? "" : " ", value);
  }
  return s.empty() ? "defaults" : s;
}

// A value the MTL file wrote as a float, as its shortest decimal (2.9, not the double nearest
// the float, 2.9000000953674316).
Json asWritten(float v) { return Json(std::strtod(fmt::format("{}", v).c_str(), nullptr)); }

Json vec3(const Vec3f& v) {
  Json a = Json::array();
  for (int k = 0; k < 3; ++k) a.push(double(v[k]));
  return a;
}

Json textureJson(const char* slot, const TextureMap& map, const SceneTextures* textures,
                 uint32_t material) {
  Json t = Json::object();
  t["slot"] = slot;
  t["file"] = map.file;
  t["resolved"] = map.resolvedPath.empty() ? Json() : Json(map.resolvedPath);
  t["options"] = optionsText(map.options);
  // The material's own registration of the map tells the colour space, the channel read and
  // the cached .tx (another material may read the same file with other options).
  const int id = textures && !map.resolvedPath.empty() ? textures->textureOf(material, map) : -1;
  if (id >= 0) {
    const TextureInfo& ti = textures->textures().info(id);
    t["width"] = ti.width;
    t["height"] = ti.height;
    t["channels"] = ti.channels;
    t["colorspace"] = ti.colorspace.empty() ? std::string("raw (data)") : ti.colorspace;
    if (ti.imfchan) t["channel"] = std::string(1, ti.imfchan);
    t["cached"] = ti.txPath;
  }
  return t;
}

void printTexture(std::ostream& out, const Json& t) {
  const Json* resolved = t.find("resolved");
  if (resolved->isNull()) {
    out << fmt::format("      {} {} -> (not found)\n", t.find("slot")->string(),
                       t.find("file")->string());
    return;
  }
  out << fmt::format("      {} {} -> {}\n", t.find("slot")->string(), t.find("file")->string(),
                     resolved->string());
  if (const Json* cached = t.find("cached")) {
    const Json* channel = t.find("channel");
    out << fmt::format(
        "          {}x{}, {} channels, colour space {}{}, options: {}\n", t.find("width")->number(),
        t.find("height")->number(), t.find("channels")->number(), t.find("colorspace")->string(),
        channel ? ", channel " + channel->string() : "", t.find("options")->string());
    out << fmt::format("          cached as {}\n", cached->string());
  } else {
    out << fmt::format("          options: {} (not loaded)\n", t.find("options")->string());
  }
}

bool anyTextureMap(const Model& model) {
  bool any = false;
  for (MtlMaterial m : model.materials) forEachTextureMap(m, [&](TextureMap&) { any = true; });
  return any;
}

Json lightJson(const LightDesc& l) {
  Json j = Json::object();
  j["type"] = lightTypeName(l.type);
  j["color"] = vec3(l.color);
  j["intensity"] = double(l.intensity);
  switch (l.type) {
    case LightType::Point:
      j["position"] = vec3(l.position);
      break;
    case LightType::Spot:
      j["position"] = vec3(l.position);
      j["direction"] = vec3(l.direction);
      j["cone_angle"] = double(l.coneAngle);
      j["cone_falloff"] = double(l.coneFalloff);
      break;
    case LightType::Directional:
      j["direction"] = vec3(l.direction);
      break;
    case LightType::Sphere:
      j["position"] = vec3(l.position);
      j["radius"] = double(l.radius);
      break;
    case LightType::Quad:
      j["corner"] = vec3(l.corner);
      j["edge1"] = vec3(l.edge1);
      j["edge2"] = vec3(l.edge2);
      j["two_sided"] = l.twoSided;
      break;
  }
  return j;
}

std::string lightText(const Json& l) {
  std::string s = l.find("type")->string();
  for (const auto& [key, value] : l.members()) {
    if (key == "type") continue;
    if (value.isArray()) {
      const auto& v = value.items();
      s += fmt::format(" {} ({:.4g}, {:.4g}, {:.4g})", key, v[0].number(), v[1].number(),
                       v[2].number());
    } else if (value.type() == Json::Type::Bool) {
      s += fmt::format(" {} {}", key, value.boolean() ? "yes" : "no");
    } else {
      s += fmt::format(" {} {:.4g}", key, value.number());
    }
  }
  return s;
}

// The whole report as data: `illum info --json` prints it, and the text form is printed from it,
// so the two cannot disagree (docs/info-schema.json describes it).
Json infoReport(const PreparedScene& scene, const OutputPlan& outputs,
                const Diagnostics& diagnostics) {
  const Model& model = scene.model;
  const ObjData& obj = model.obj;
  const SceneDescription& d = scene.description;
  Json r = Json::object();
  r["illum"] = ILLUM_VERSION;
  r["scene_file"] = d.sceneFile.empty() ? Json() : Json(d.sceneFile.string());

  Json o = Json::object();
  o["path"] = model.objPath.string();
  o["vertices"] = uint64_t(obj.positions.size());
  o["texcoords"] = uint64_t(obj.texcoords.size());
  o["normals"] = uint64_t(obj.normals.size());
  o["parameter_vertices"] = uint64_t(obj.paramVertices.size());
  o["vertex_colors"] = !obj.vertexColors.empty();
  o["faces"] = uint64_t(model.faceCount);
  o["triangles"] = uint64_t(model.triangleCount);
  o["lines"] = uint64_t(obj.lines.size());
  o["points"] = uint64_t(obj.points.size());
  if (model.bounds.empty()) {
    o["bounds"] = Json();
  } else {
    Json b = Json::object();
    b["min"] = vec3(model.bounds.lo);
    b["max"] = vec3(model.bounds.hi);
    o["bounds"] = b;
  }
  Json groups = Json::array();
  for (const auto& set : obj.groupSets) {
    Json names = Json::array();
    for (const auto& n : set) names.push(n);
    groups.push(names);
  }
  o["group_sets"] = groups;
  Json objects = Json::array();
  for (const auto& n : obj.objectNames) objects.push(n);
  o["objects"] = objects;
  Json libs = Json::array();
  for (const auto& use : model.libraryUses) {
    Json l = Json::object();
    l["name"] = use.name;
    l["line"] = uint64_t(use.loc.line);
    l["path"] = use.path.empty() ? Json() : Json(use.path);
    libs.push(l);
  }
  o["mtllibs"] = libs;
  // The free-form statements the surface reader takes (scene/freeform_surfaces.h) are not
  // listed: its warnings name what it could not use, and "free_form" counts the result.
  static const std::set<std::string_view> kReadFreeForm = {
      "cstype", "deg",  "bmat", "step", "ctech", "stech", "surf",
      "curv2",  "parm", "trim", "hole", "sp",    "end",  "bzp",  "cdp",  "res"};
  std::map<std::string, std::vector<uint32_t>> byKeyword;
  for (const auto& st : obj.unrenderedStatements)
    if (!kReadFreeForm.count(st.keyword)) byKeyword[st.keyword].push_back(st.loc.line);
  Json freeForm = Json::object();
  freeForm["surfaces"] = uint64_t(model.freeForm.surfaces);
  freeForm["triangles"] = uint64_t(model.freeForm.triangles);
  freeForm["dropped"] = uint64_t(model.freeForm.dropped);
  o["free_form"] = freeForm;
  Json unrendered = Json::array();
  for (const auto& [kw, lines] : byKeyword) {
    Json u = Json::object();
    u["keyword"] = kw;
    u["count"] = uint64_t(lines.size());
    Json ls = Json::array();
    for (uint32_t line : lines) ls.push(line);
    u["lines"] = ls;
    unrendered.push(u);
  }
  o["not_rendered"] = unrendered;
  r["obj"] = o;

  r["policy"] = policyName(scene.policy);
  Json materials = Json::array();
  const std::vector<size_t>& triangles = model.trianglesPerMaterial;
  for (size_t i = 0; i < model.materials.size(); ++i) {
    // The default material is listed only when some face uses it.
    if (i == 0 && (i >= triangles.size() || triangles[i] == 0)) continue;
    const MtlMaterial& m = model.materials[i];
    const MaterialInterpretation& interp = scene.interpretations[i];
    Json j = Json::object();
    j["index"] = uint64_t(i);
    j["name"] = m.name;
    const std::string src = libraryPathOf(model, m);
    j["file"] = src.empty() ? Json() : Json(src);
    j["line"] = src.empty() ? Json() : Json(uint64_t(m.loc.line));
    j["triangles"] = uint64_t(i < triangles.size() ? triangles[i] : 0);
    j["illum"] = m.illum ? asWritten(*m.illum) : Json();
    j["interpretation"] = interp.summary;
    Json notes = Json::array(), warnings = Json::array();
    for (const auto& n : interp.notes) notes.push(n);
    for (const auto& w : interp.warnings) warnings.push(w);
    j["notes"] = notes;
    j["warnings"] = warnings;
    Json maps = Json::array();
    auto add = [&](const char* slot, const std::optional<TextureMap>& map) {
      if (map) maps.push(textureJson(slot, *map, scene.textures.get(), uint32_t(i)));
    };
    add("map_Ka", m.map_Ka);
    add("map_Kd", m.map_Kd);
    add("map_Ks", m.map_Ks);
    add("map_Ke", m.map_Ke);
    add("map_Ns", m.map_Ns);
    add("map_d", m.map_d);
    add("map_Tr", m.map_Tr);
    add("decal", m.decal);
    add("disp", m.disp);
    add("bump", m.bump);
    add("norm", m.norm);
    add("refl -type sphere", m.reflSphere);
    static const char* kFaces[6] = {"refl -type cube_top",   "refl -type cube_bottom",
                                    "refl -type cube_front", "refl -type cube_back",
                                    "refl -type cube_left",  "refl -type cube_right"};
    for (size_t f = 0; f < 6; ++f) add(kFaces[f], m.reflCube[f]);
    add("map_Pr", m.map_Pr);
    add("map_Pm", m.map_Pm);
    j["maps"] = maps;
    Json kept = Json::array();
    for (const auto& st : m.otherStatements) kept.push(st.keyword);
    j["kept_not_shaded"] = kept;
    materials.push(j);
  }
  r["materials"] = materials;

  const ScenePlan& plan = scene.plan;
  const RenderDesc& rd = d.render;
  Json render = Json::object();
  render["width"] = rd.width;
  render["height"] = rd.height;
  render["spp"] = rd.spp;
  render["max_depth"] = rd.maxDepth;
  render["seed"] = uint64_t(rd.seed);
  render["threads"] = rd.threads;
  render["sampler"] = rd.sampler;
  render["policy"] = rd.policy;
  render["ambient"] = vec3(rd.ambient);
  r["render"] = render;

  const Camera& c = plan.camera;
  // A [lookdev] scene renders through the stage's own camera, not the scene file's.
  const CameraDesc& desc = scene.lookdev ? scene.lookdev->cameraDesc() : d.camera;
  Json cam = Json::object();
  cam["type"] = c.orthographic ? "orthographic" : "perspective";
  cam["auto"] = !desc.from;
  cam["position"] = vec3(c.origin);
  cam["target"] = vec3(desc.to               ? *desc.to
                       : plan.framed.empty() ? Vec3f(0.0f)
                                             : plan.framed.center());
  cam["direction"] = vec3(c.forward);
  cam["up"] = vec3(c.up);
  if (c.orthographic)
    cam["height"] = double(2 * c.halfHeight);
  else
    cam["fov"] = double(desc.fov);
  cam["why"] = plan.cameraWhy;
  r["camera"] = cam;

  const LightCensus& census = plan.census;
  Json lights = Json::object();
  lights["count"] = uint64_t(census.count());
  lights["emissive_triangles"] = uint64_t(census.emissiveTriangles);
  Json list = Json::array();
  for (const LightDesc& l : plan.lights) list.push(lightJson(l));
  lights["lights"] = list;
  lights["studio"] = plan.studio;
  lights["summary"] = census.text();
  r["lights"] = lights;
  Json env = Json::object();
  const EnvironmentPlan& e = plan.environment;
  env["kind"] = e.kind == EnvironmentPlan::Kind::Map       ? "map"
                : e.kind == EnvironmentPlan::Kind::Uniform ? "uniform"
                                                           : "none";
  if (e.kind == EnvironmentPlan::Kind::Uniform) env["radiance"] = vec3(e.radiance);
  if (e.kind == EnvironmentPlan::Kind::Map) {
    env["map"] = d.environment.map.string();
    env["intensity"] = double(d.environment.intensity);
    env["rotation"] = double(d.environment.rotation);
  }
  env["default"] = e.isDefault || plan.studio;
  env["summary"] = e.summary;
  r["environment"] = env;

  Json out = Json::object();
  out["file"] = outputs.output.string();
  out["from"] = outputs.outputFrom;
  out["preview"] = outputs.preview.empty() ? Json() : Json(outputs.preview.string());
  Json aovs = Json::array();
  for (const auto& a : d.output.aovs) aovs.push(a);
  out["aovs"] = aovs;
  r["outputs"] = out;

  Json warnings = Json::array();
  for (const Diagnostic& diag : diagnostics.all()) warnings.push(diagnosticEvent(diag));
  r["warnings"] = warnings;
  r["warning_count"] = uint64_t(diagnostics.warningCount());
  // Past each category's first kKeptPerCategory, warnings are only counted (core/diagnostics.h).
  Json folded = Json::object();
  for (const auto& [category, count] : diagnostics.folded()) folded[category] = uint64_t(count);
  r["warnings_not_listed"] = folded;
  return r;
}

// The report with every string printable() (core/diagnostics.h), for the text form: names and
// paths come from files and scene files, and a terminal must never receive their control
// characters or bytes that are not UTF-8 (README, Security). The JSON form escapes them itself.
Json printableStrings(const Json& v) {
  switch (v.type()) {
    case Json::Type::String:
      return Json(printable(v.string()));
    case Json::Type::Array: {
      Json a = Json::array();
      for (const Json& item : v.items()) a.push(printableStrings(item));
      return a;
    }
    case Json::Type::Object: {
      Json o = Json::object();
      for (const auto& [key, member] : v.members()) o[printable(key)] = printableStrings(member);
      return o;
    }
    default:
      return v;
  }
}

std::string joined(const Json& array, const char* separator, size_t limit) {
  std::string s;
  for (size_t i = 0; i < array.items().size() && i < limit; ++i)
    s += (i ? separator : "") + array.items()[i].string();
  if (array.items().size() > limit) s += std::string(separator) + "...";
  return s;
}

void printReport(std::ostream& out, const Json& r, const Diagnostics& diagnostics) {
  auto num = [](const Json& j, const char* key) { return j.find(key)->number(); };
  auto str = [](const Json& j, const char* key) { return j.find(key)->string(); };
  auto v3 = [](const Json& j, const char* key) {
    const auto& v = j.find(key)->items();
    return fmt::format("({:.4g}, {:.4g}, {:.4g})", v[0].number(), v[1].number(), v[2].number());
  };
  out << fmt::format("illum {} info\n", str(r, "illum"));
  if (!r.find("scene_file")->isNull()) out << fmt::format("scene file  {}\n", str(r, "scene_file"));
  const Json& o = *r.find("obj");
  out << fmt::format("obj         {}\n", str(o, "path"));
  out << fmt::format("  vertices  {} v, {} vt, {} vn, {} vp{}\n", num(o, "vertices"),
                     num(o, "texcoords"), num(o, "normals"), num(o, "parameter_vertices"),
                     o.find("vertex_colors")->boolean() ? " (with vertex colours)" : "");
  out << fmt::format("  elements  {} faces -> {} triangles, {} lines, {} point statements\n",
                     num(o, "faces"), num(o, "triangles"), num(o, "lines"), num(o, "points"));
  if (const Json& b = *o.find("bounds"); !b.isNull())
    out << fmt::format("  bounds    {} - {}\n", v3(b, "min"), v3(b, "max"));
  {
    const Json& sets = *o.find("group_sets");
    std::string groups;
    for (size_t i = 0; i < sets.items().size(); ++i) {
      if (i == 12) {
        groups += " ...";
        break;
      }
      groups += (groups.empty() ? "{" : ", {") + joined(sets.items()[i], " ", size_t(-1)) + "}";
    }
    out << fmt::format("  groups    {} sets: {}\n", sets.items().size(), groups);
    const Json& objects = *o.find("objects");
    if (!objects.items().empty())
      out << fmt::format("  objects   {}: {}\n", objects.items().size(), joined(objects, ", ", 12));
  }
  for (const Json& lib : o.find("mtllibs")->items())
    out << fmt::format("  mtllib    {} (line {}) -> {}\n", str(lib, "name"), num(lib, "line"),
                       lib.find("path")->isNull() ? "(not loaded)" : str(lib, "path"));
  if (const Json& ff = *o.find("free_form"); num(ff, "surfaces") + num(ff, "dropped") > 0)
    out << fmt::format(
        "  free-form {} surface(s) -> {} triangles{}\n", num(ff, "surfaces"), num(ff, "triangles"),
        num(ff, "dropped") ? fmt::format(", {} not rendered (see the warnings)", num(ff, "dropped"))
                           : "");
  if (const Json& u = *o.find("not_rendered"); !u.items().empty()) {
    out << "  not rendered (kept):\n";
    for (const Json& k : u.items()) {
      const auto& lines = k.find("lines")->items();
      std::string where;
      for (size_t i = 0; i < lines.size() && i < 8; ++i)
        where += fmt::format("{}{}", i ? ", " : "", lines[i].number());
      out << fmt::format("    {:<10} x{} (line {}{})\n", str(k, "keyword"), num(k, "count"), where,
                         lines.size() > 8 ? ", ..." : "");
    }
  }

  const Json& materials = *r.find("materials");
  out << fmt::format("materials   {} (policy '{}')\n", materials.items().size(), str(r, "policy"));
  for (const Json& m : materials.items()) {
    const Json& file = *m.find("file");
    out << fmt::format("  [{}] {}{}  ({} triangles)\n", num(m, "index"), str(m, "name"),
                       file.isNull() ? "" : fmt::format("  {}:{}", file.string(), num(m, "line")),
                       num(m, "triangles"));
    const Json& illum = *m.find("illum");
    out << fmt::format("      illum {} -> {}\n",
                       illum.isNull() ? std::string("(none)") : fmt::format("{}", illum.number()),
                       str(m, "interpretation"));
    for (const Json& n : m.find("notes")->items()) out << "      note: " << n.string() << '\n';
    for (const Json& w : m.find("warnings")->items())
      out << "      warning: " << w.string() << '\n';
    for (const Json& t : m.find("maps")->items()) printTexture(out, t);
    if (const Json& kept = *m.find("kept_not_shaded"); !kept.items().empty())
      out << "      kept, not shaded: " << joined(kept, " ", size_t(-1)) << '\n';
  }

  const Json& cam = *r.find("camera");
  out << fmt::format("camera      {} from {} to {}, up {}, {}\n", str(cam, "type"),
                     v3(cam, "position"), v3(cam, "target"), v3(cam, "up"),
                     cam.find("fov") ? fmt::format("fov {:g} deg", num(cam, "fov"))
                                     : fmt::format("height {:.4g}", num(cam, "height")));
  out << fmt::format("            {}\n", str(cam, "why"));
  const Json& rd = *r.find("render");
  out << fmt::format(
      "render      {}x{}, {} spp, max depth {}, seed {}, sampler {}, threads {}\n",
      num(rd, "width"), num(rd, "height"), num(rd, "spp"), num(rd, "max_depth"), num(rd, "seed"),
      str(rd, "sampler"),
      num(rd, "threads") == 0 ? std::string("all cores") : fmt::format("{}", num(rd, "threads")));
  const Json& lights = *r.find("lights");
  out << fmt::format("lights      {}\n", str(lights, "summary"));
  for (const Json& l : lights.find("lights")->items()) out << "  " << lightText(l) << '\n';
  const Json& outputs = *r.find("outputs");
  const Json& preview = *outputs.find("preview");
  out << fmt::format("output      {} ({}){}{}\n", str(outputs, "file"), str(outputs, "from"),
                     preview.isNull() ? "" : ", preview " + preview.string(),
                     outputs.find("aovs")->items().empty()
                         ? ""
                         : ", AOVs " + joined(*outputs.find("aovs"), ",", size_t(-1)));
  out << fmt::format("warnings    {}\n", diagnostics.warningCount());
  diagnostics.print(out);
}

}  // namespace

int runInfo(const InfoOptions& opt) {
  PreparedScene scene;
  if (int rc = describeScene(opt.scene, opt.sets, scene.description)) return rc;
  if (opt.noPreview && !opt.preview.empty()) {
    std::cerr << "illum: error: --preview and --no-preview contradict each other\n";
    return kExitUsage;
  }
  Diagnostics diagnostics;
  LoadOptions load;
  for (const auto& p : opt.searchPaths) load.searchPaths.emplace_back(p);
  // Reads stay inside the scene's folders unless the user says otherwise (README, Security).
  if (!opt.allowOutside) {
    if (std::string problem = sceneObjOutside(scene.description, opt.searchPaths);
        !problem.empty()) {
      std::cerr << "illum: error: " << printable(problem) << '\n';
      return kExitLoad;
    }
    load.allowedRoots = sceneReadRoots(scene.description, opt.searchPaths);
  }
  try {
    // Counts and bounds need no mesh: the OBJ's faces are only counted when that is all there
    // is to report. The auto camera and the studio weigh the faces' directions: from the
    // counted triangles' corners when every face is a plain triangle without vn (a mesh would
    // neither triangulate nor turn over any of them), else from the mesh. Texture maps need the
    // mesh too (their checks look at each triangle's vt; `disp` displaces it). Such models are
    // loaded again, in full.
    const bool autoView = !scene.description.camera.from || scene.description.sceneFile.empty();
    if (scene.description.lookdev.given) {
      // A [lookdev] scene: the stage, as render builds it (loadLookdevScene fills the plan).
      loadLookdevScene(scene, load, diagnostics);
    } else {
      load.buildMesh = false;
      load.recordCountedTriangles = autoView;
      loadPreparedScene(scene, load, diagnostics);
      const ObjData& obj = scene.model.obj;
      const bool countedSuffice =
          !autoView || (obj.faces.empty() && obj.counted.onlyPlainTriangles);
      if (!countedSuffice || anyTextureMap(scene.model)) {
        diagnostics = Diagnostics();
        load.buildMesh = true;
        loadPreparedScene(scene, load, diagnostics);
      }
      // A scene render refuses is refused here with render's message and exit code (README:
      // info tells what that render will do), rather than reported as if it would render.
      if (std::string empty = emptySceneReason(scene, diagnostics); !empty.empty())
        throw LoadError(empty);
      planRender(scene, diagnostics, false);
      checkSupportedRange(scene);
    }
  } catch (const LoadError& e) {
    printDiagnostics(diagnostics);
    std::cerr << "illum: error: " << printable(e.what()) << '\n';
    return kExitLoad;
  }
  const OutputPlan outputs = planOutputs(opt.output, opt.preview, opt.noPreview, scene.description);
  // The outputs that render would refuse are refused here, with its message and exit code.
  if (const OutputProblem p = checkOutputs(outputs, scene.description, opt.allowOutside);
      p.exitCode != kExitOk) {
    printDiagnostics(diagnostics);
    std::cerr << "illum: error: " << printable(p.message) << '\n';
    return p.exitCode;
  }
  const Json report = infoReport(scene, outputs, diagnostics);
  if (opt.json)
    std::cout << report.dump();
  else
    printReport(std::cout, printableStrings(report), diagnostics);
  if (opt.strict && diagnostics.warningCount() > 0) return kExitLoad;
  return kExitOk;
}

}  // namespace illum
