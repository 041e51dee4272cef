#include <fmt/format.h>

#include <iostream>
#include <map>

#include "app/cli.h"
#include "app/commands.h"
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
    std::string item = g;
    if (g == "-o")
      item += " " + v3(o.offset);
    else if (g == "-s")
      item += " " + v3(o.scale);
    else if (g == "-t")
      item += " " + v3(o.turbulence);
    else if (g == "-mm")
      item += fmt::format(" {:g} {:g}", o.mmBase, o.mmGain);
    else if (g == "-bm")
      item += fmt::format(" {:g}", o.bumpMultiplier);
    else if (g == "-boost")
      item += fmt::format(" {:g}", o.boost);
    else if (g == "-clamp")
      item += std::string(" ") + onOff(o.clamp);
    else if (g == "-blendu")
      item += std::string(" ") + onOff(o.blendu);
    else if (g == "-blendv")
      item += std::string(" ") + onOff(o.blendv);
    else if (g == "-cc")
      item += std::string(" ") + onOff(o.colorCorrection);
    else if (g == "-imfchan" && o.imfchan)
      item += std::string(" ") + o.imfchan;
    else if (g == "-texres")
      item += fmt::format(" {}", o.texres);
    else if (g == "-type")
      item += " " + o.type;
    else if (g == "-colorspace")
      item += " " + o.colorspace;
    s += (s.empty() ? "" : " ") + item;
  }
  return s.empty() ? "defaults" : s;
}

void printTexture(std::ostream& out, const char* slot, const std::optional<TextureMap>& map,
                  const SceneTextures* textures) {
  if (!map) return;
  if (map->resolvedPath.empty()) {
    out << fmt::format("      {} {} -> (not found)\n", slot, map->file);
    return;
  }
  // Find its registration to report the colour space and the cached .tx.
  const TextureInfo* info = nullptr;
  if (textures)
    for (size_t i = 0; i < textures->textures().size(); ++i) {
      const TextureInfo& ti = textures->textures().info(int(i));
      if (ti.resolvedPath == map->resolvedPath && ti.keyword == map->keyword) info = &ti;
    }
  out << fmt::format("      {} {} -> {}\n", slot, map->file, map->resolvedPath);
  if (info) {
    out << fmt::format(
        "          {}x{}, {} channels, colour space {}{}, options: {}\n", info->width, info->height,
        info->channels, info->colorspace.empty() ? "raw (data)" : info->colorspace,
        info->imfchan ? fmt::format(", channel {}", info->imfchan) : "", optionsText(map->options));
    out << fmt::format("          cached as {}\n", info->txPath);
  } else {
    out << fmt::format("          options: {} (not loaded)\n", optionsText(map->options));
  }
}

bool anyTextureMap(const Model& model) {
  bool any = false;
  for (MtlMaterial m : model.materials) forEachTextureMap(m, [&](TextureMap&) { any = true; });
  return any;
}

}  // namespace

int runInfo(const InfoOptions& opt) {
  PreparedScene scene;
  if (int rc = describeScene(opt.scene, opt.sets, scene.description)) return rc;
  Diagnostics diagnostics;
  LoadOptions load;
  for (const auto& p : opt.searchPaths) load.searchPaths.emplace_back(p);
  // Reads stay inside the scene's folders unless the user says otherwise (README, Security).
  if (!opt.allowOutside) {
    if (std::string problem = sceneObjOutside(scene.description, opt.searchPaths);
        !problem.empty()) {
      std::cerr << "illum: error: " << problem << '\n';
      return kExitLoad;
    }
    load.allowedRoots = sceneReadRoots(scene.description, opt.searchPaths);
  }
  try {
    // info reports counts and bounds: the OBJ's faces are counted, no mesh is built. Texture
    // maps need the mesh (their checks look at each triangle's vt; `disp` displaces it), so a
    // model with any map is loaded again in full.
    load.buildMesh = false;
    loadPreparedScene(scene, load, diagnostics);
    if (anyTextureMap(scene.model)) {
      diagnostics = Diagnostics();
      load.buildMesh = true;
      loadPreparedScene(scene, load, diagnostics);
    }
    loadTextures(scene, diagnostics);
  } catch (const LoadError& e) {
    std::cerr << "illum: error: " << e.what() << '\n';
    return kExitLoad;
  }
  const Model& model = scene.model;
  const ObjData& obj = model.obj;
  std::ostream& out = std::cout;

  out << fmt::format("illum {} info\n", ILLUM_VERSION);
  if (!scene.description.sceneFile.empty())
    out << fmt::format("scene file  {}\n", scene.description.sceneFile.string());
  out << fmt::format("obj         {}\n", model.objPath.string());
  out << fmt::format("  vertices  {} v, {} vt, {} vn, {} vp{}\n", obj.positions.size(),
                     obj.texcoords.size(), obj.normals.size(), obj.paramVertices.size(),
                     obj.vertexColors.empty() ? "" : " (with vertex colours)");
  out << fmt::format("  elements  {} faces -> {} triangles, {} lines, {} point statements\n",
                     model.faceCount, model.triangleCount, obj.lines.size(), obj.points.size());
  if (!model.bounds.empty())
    out << fmt::format("  bounds    ({:.4g}, {:.4g}, {:.4g}) - ({:.4g}, {:.4g}, {:.4g})\n",
                       model.bounds.lo.x, model.bounds.lo.y, model.bounds.lo.z, model.bounds.hi.x,
                       model.bounds.hi.y, model.bounds.hi.z);
  {
    std::string groups;
    size_t shown = 0;
    for (const auto& set : obj.groupSets) {
      if (shown++ == 12) {
        groups += " ...";
        break;
      }
      std::string names;
      for (const auto& n : set) names += (names.empty() ? "" : " ") + n;
      groups += (groups.empty() ? "" : ", ") + ("{" + names + "}");
    }
    out << fmt::format("  groups    {} sets: {}\n", obj.groupSets.size(), groups);
    if (!obj.objectNames.empty()) {
      std::string names;
      for (size_t i = 0; i < obj.objectNames.size() && i < 12; ++i)
        names += (i ? ", " : "") + obj.objectNames[i];
      out << fmt::format("  objects   {}: {}{}\n", obj.objectNames.size(), names,
                         obj.objectNames.size() > 12 ? " ..." : "");
    }
  }
  for (const auto& lib : obj.materialLibraries) {
    bool loaded = false;
    std::string path;
    for (const auto& l : model.libraries)
      if (std::filesystem::path(l.path).filename() == std::filesystem::path(lib.name).filename()) {
        loaded = true;
        path = l.path;
      }
    out << fmt::format("  mtllib    {} (line {}) -> {}\n", lib.name, lib.loc.line,
                       loaded ? path : "(not loaded)");
  }
  if (!obj.unrenderedStatements.empty()) {
    std::map<std::string, std::vector<uint32_t>> byKeyword;
    for (const auto& st : obj.unrenderedStatements) byKeyword[st.keyword].push_back(st.loc.line);
    out << "  not rendered (kept):\n";
    for (const auto& [kw, lines] : byKeyword) {
      std::string where;
      for (size_t i = 0; i < lines.size() && i < 8; ++i)
        where += (i ? ", " : "") + std::to_string(lines[i]);
      out << fmt::format("    {:<10} x{} (line {}{})\n", kw, lines.size(), where,
                         lines.size() > 8 ? ", ..." : "");
    }
  }

  out << fmt::format("materials   {} (policy '{}')\n", model.materials.size(),
                     policyName(scene.policy));
  const std::vector<size_t>& triangles = model.trianglesPerMaterial;
  for (size_t i = 0; i < model.materials.size(); ++i) {
    const MtlMaterial& m = model.materials[i];
    const MaterialInterpretation& interp = scene.interpretations[i];
    std::string src = libraryPathOf(model, m);
    out << fmt::format("  [{}] {}{}  ({} triangles)\n", i, m.name,
                       src.empty() ? "" : fmt::format("  {}:{}", src, m.loc.line), triangles[i]);
    out << fmt::format("      illum {} -> {}\n",
                       m.illum ? fmt::format("{:g}", *m.illum) : std::string("(none)"),
                       interp.summary);
    for (const auto& n : interp.notes) out << "      note: " << n << '\n';
    for (const auto& w : interp.warnings) out << "      warning: " << w << '\n';
    printTexture(out, "map_Ka", m.map_Ka, scene.textures.get());
    printTexture(out, "map_Kd", m.map_Kd, scene.textures.get());
    printTexture(out, "map_Ks", m.map_Ks, scene.textures.get());
    printTexture(out, "map_Ke", m.map_Ke, scene.textures.get());
    printTexture(out, "map_Ns", m.map_Ns, scene.textures.get());
    printTexture(out, "map_d", m.map_d, scene.textures.get());
    printTexture(out, "decal", m.decal, scene.textures.get());
    printTexture(out, "disp", m.disp, scene.textures.get());
    printTexture(out, "bump", m.bump, scene.textures.get());
    printTexture(out, "norm", m.norm, scene.textures.get());
    printTexture(out, "refl -type sphere", m.reflSphere, scene.textures.get());
    static const char* kFaces[6] = {"refl -type cube_top",   "refl -type cube_bottom",
                                    "refl -type cube_front", "refl -type cube_back",
                                    "refl -type cube_left",  "refl -type cube_right"};
    for (size_t f = 0; f < 6; ++f)
      printTexture(out, kFaces[f], m.reflCube[f], scene.textures.get());
    printTexture(out, "map_Pr", m.map_Pr, scene.textures.get());
    printTexture(out, "map_Pm", m.map_Pm, scene.textures.get());
    if (!m.otherStatements.empty()) {
      std::string kws;
      for (const auto& st : m.otherStatements) kws += " " + st.keyword;
      out << "      kept, not shaded:" << kws << '\n';
    }
  }
  size_t emissive = 0;
  for (size_t i = 0; i < model.materials.size(); ++i)
    if (scene.interpretations[i].params.emissive()) emissive += triangles[i];
  out << fmt::format("lights      {} emissive triangles, {} scene-file lights\n", emissive,
                     scene.description.lights.size());
  auto all = diagnostics.all();
  out << fmt::format("warnings    {}\n", diagnostics.warningCount());
  diagnostics.print(out);
  if (opt.strict && diagnostics.warningCount() > 0) return kExitLoad;
  return kExitOk;
}

}  // namespace illum
