#include "app/scene_setup.h"

#include <fmt/format.h>

#include <chrono>
#include <iostream>
#include <map>

#include "app/cli.h"
#include "app/studio.h"
#include "scene/mesh_layout.h"
#include "scene/mtl_parser.h"
#include "scene/supported_range.h"

namespace illum {

namespace {
double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

// A description from the scene file alone (load error, exit 2) and then with the command
// line's overrides (usage error, exit 1), so the user learns whose mistake it is.
int describeScene(const std::string& scene, const std::vector<std::string>& sets,
                  SceneDescription& out) {
  try {
    out = loadSceneDescription(scene, {});
  } catch (const SceneFileError& e) {
    std::cerr << "illum: error: " << printable(e.what()) << '\n';
    return kExitLoad;
  }
  if (sets.empty()) return kExitOk;
  try {
    out = loadSceneDescription(scene, sets);
  } catch (const std::exception& e) {
    std::cerr << "illum: error: in --set/shorthand options: " << printable(e.what()) << '\n';
    return kExitUsage;
  }
  return kExitOk;
}

void loadPreparedScene(PreparedScene& scene, const LoadOptions& options, Diagnostics& diagnostics) {
  auto t0 = std::chrono::steady_clock::now();
  // (A scene file's obj that is not there: said at its line.)
  const SceneDescription& d = scene.description;
  std::error_code ec;
  if (!d.objAt.file.empty() && !std::filesystem::exists(d.objPath, ec))
    throw LoadError(
        fmt::format("{}OBJ file '{}' does not exist", d.objAt.prefix(), d.objPath.string()));
  scene.policy = parsePolicy(scene.description.render.policy).value_or(kDefaultPolicy);
  LoadOptions load = options;
  load.implicitLibrary = scene.policy == Policy::Blender;
  scene.model = loadModel(d.objPath, load, diagnostics);
  scene.loadSeconds = secondsSince(t0);

  scene.interpretations.clear();
  // Blender 3.4's importer keeps vertex colours as an attribute that no material reads.
  if (scene.policy == Policy::Blender) {
    scene.model.mesh.vertexColors.clear();
    scene.model.mesh.vertexColors.shrink_to_fit();
  }
  for (size_t i = 0; i < scene.model.materials.size(); ++i) {
    const MtlMaterial& m = scene.model.materials[i];
    MaterialInterpretation interp = interpretMtl(mtlInputsOf(m), scene.policy);
    for (const auto& w : interp.warnings)
      diagnostics.warn(libraryPathOf(scene.model, m), int(m.loc.line), 0,
                       fmt::format("material '{}': {}", excerpt(m.name), w), "material-model");
    scene.interpretations.push_back(std::move(interp));
  }
}

std::vector<NamedInput> sceneInputs(const PreparedScene& scene) {
  const SceneDescription& d = scene.description;
  std::vector<NamedInput> in;
  if (!d.sceneFile.empty()) in.push_back({d.sceneFile, "the scene file"});
  in.push_back({d.objPath, d.lookdev.given ? "the lookdev library" : "the OBJ"});
  for (const MtlLibrary& lib : scene.model.libraries)
    in.push_back({lib.path, "a material library"});
  addTextureInputs(scene.model.materials, in);
  if (!d.environment.map.empty()) in.push_back({d.environment.map, "the environment map"});
  return in;
}

void addTextureInputs(const std::vector<MtlMaterial>& materials, std::vector<NamedInput>& inputs) {
  for (MtlMaterial m : materials)
    forEachTextureMap(m, [&](TextureMap& t) {
      inputs.push_back(
          {t.resolvedPath, fmt::format("a texture of material '{}'", excerpt(m.name))});
    });
}

std::string emptySceneReason(const PreparedScene& scene, const Diagnostics& diagnostics) {
  // Model::triangleCount counts the faces when no mesh was built (illum info).
  if (scene.renderMesh().triangleCount() > 0 || scene.model.triangleCount > 0) {
    // Faces on one point or one axis-parallel line have no area: the image would be empty, and
    // the auto camera would frame nothing.
    const Bounds3f& b = scene.model.bounds;
    const Vec3f e = b.diagonal();
    if (scene.displaced || b.empty() || (e.x > 0) + (e.y > 0) + (e.z > 0) >= 2) return {};
    const std::string where =
        e.x > 0 || e.y > 0 || e.z > 0
            ? fmt::format("lie on one line along {}", e.x > 0   ? "x"
                                                      : e.y > 0 ? "y"
                                                                : "z")
            : fmt::format("are one point, ({}, {}, {})", b.lo.x, b.lo.y, b.lo.z);
    return fmt::format("{}: nothing to render: its faces have no area (the vertices they use {})",
                       scene.description.objPath.string(), where);
  }
  const ObjData& obj = scene.model.obj;
  // Faces skipped for their indices or for having fewer than three corners (not `l` or `p`
  // elements: a file of one bad `l` has no faces, and a 2-corner face was "no faces at all").
  size_t skipped = 0;
  for (const Diagnostic& d : diagnostics.all())
    if (d.category == "obj-index" && ((d.message.find("element skipped") != std::string::npos &&
                                       d.message.find("in 'f'") != std::string::npos) ||
                                      d.message.starts_with("face with ")))
      ++skipped;
  size_t curves = 0;
  for (const RawStatement& r : obj.unrenderedStatements) curves += r.keyword == "curv";
  const size_t droppedSurfaces = scene.model.freeForm.dropped;
  // (Past kKeptPerCategory the index warnings are only counted: then "at least".)
  const auto folded = diagnostics.folded();
  const bool more = folded.count("obj-index") > 0;
  std::string why;
  if (skipped > 0)
    why = fmt::format(
        "every face was skipped ({}{} face(s) with bad indices or too few corners: "
        "see the warnings)",
        more ? "more than " : "", skipped);
  else if (!obj.lines.empty() || !obj.points.empty())
    why = fmt::format(
        "it has only points and lines ({} `l`, {} `p` statements), which illum "
        "does not render",
        obj.lines.size(), obj.points.size());
  else if (droppedSurfaces > 0)
    why = fmt::format("none of its {} free-form surface(s) could be used (see the warnings)",
                      droppedSurfaces);
  else if (curves > 0)
    why = fmt::format(
        "it has only free-form space curves ({} curv statements), which are not rendered "
        "(obj-mtl-spec.md §1.5)",
        curves);
  else
    why = "it has no faces (`f` statements) at all";
  return fmt::format("{}: nothing to render: {}", scene.description.objPath.string(), why);
}

RenderSettings renderSettings(const RenderDesc& r) {
  RenderSettings s;
  s.width = r.width;
  s.height = r.height;
  s.spp = r.spp;
  s.maxDepth = r.maxDepth;
  s.seed = r.seed;
  s.threads = r.threads;
  s.independentSamples = r.sampler == "independent";
  return s;
}

void loadTextures(PreparedScene& scene, Diagnostics& diagnostics) {
  if (scene.textures) return;
  auto t0 = std::chrono::steady_clock::now();
  scene.textures = std::make_unique<SceneTextures>();
  scene.textures->load(scene.model, diagnostics, scene.policy);
  if (scene.textures->anyDisplacement()) {
    scene.displacedMesh = scene.textures->displace(scene.model.mesh, diagnostics);
    scene.displaced = true;
  }
  scene.textureSeconds = secondsSince(t0);
}

std::string LightCensus::text() const {
  std::vector<std::string> parts;
  if (emissiveTriangles > 0)
    parts.push_back(fmt::format("{} emissive triangle{}", emissiveTriangles,
                                emissiveTriangles == 1 ? "" : "s"));
  std::map<std::string, size_t> byType;
  for (const std::string& t : sceneLights) ++byType[t];
  for (const auto& [type, n] : byType)
    parts.push_back(fmt::format("{} {} light{}", n, type, n == 1 ? "" : "s"));
  if (studioKey) parts.push_back("the studio's key light");
  std::string list;
  for (size_t i = 0; i < parts.size(); ++i)
    list += (i == 0 ? "" : i + 1 == parts.size() ? " and " : ", ") + parts[i];
  return fmt::format("{} light{}{}{}; environment: {}", count(), count() == 1 ? "" : "s",
                     list.empty() ? "" : " (", list.empty() ? "" : list + ")", environment);
}

const char* lightTypeName(LightType type) {
  switch (type) {
    case LightType::Point:
      return "point";
    case LightType::Spot:
      return "spot";
    case LightType::Directional:
      return "directional";
    case LightType::Sphere:
      return "sphere";
    case LightType::Quad:
      return "quad";
  }
  return "?";
}

void planRender(PreparedScene& scene, Diagnostics& diagnostics, bool addGround) {
  ScenePlan& plan = scene.plan;
  const SceneDescription& d = scene.description;
  plan.studio = scene.studio || wantsStudio(scene);
  // The auto camera looks at the model as loaded (before the studio's ground is added). Only
  // the auto camera and the studio's ground and key light use it, and choosing it reads every
  // triangle (30 ms for a million).
  // Without a mesh (illum info of a plain OBJ), the counted triangles give the same choice.
  const ObjData::CountedFaces& counted = scene.model.obj.counted;
  if (d.camera.from && !plan.studio)
    scene.autoView = AutoView();
  else if (scene.model.mesh.triangleCount() == 0 && !counted.triangleCornerParts.empty()) {
    std::vector<TriangleList> parts;
    for (const std::vector<uint32_t>& p : counted.triangleCornerParts)
      parts.push_back(TriangleList{&scene.model.obj.positions, &p});
    scene.autoView = chooseAutoView(parts, scene.model.bounds, d.camera);
  } else
    scene.autoView = chooseAutoView(scene.model.mesh, scene.model.bounds, d.camera);
  if (addGround && plan.studio && !scene.studio) addStudioGround(scene);
  loadTextures(scene, diagnostics);
  plan.materials = shadingMaterials(scene.interpretations, scene.textures.get());

  LightCensus& census = plan.census;
  census = LightCensus();
  bool anyEmitter = !d.lights.empty();
  for (size_t i = 0; i < plan.materials.size(); ++i)
    if (plan.materials[i].emissive() && i < scene.model.trianglesPerMaterial.size()) {
      anyEmitter = true;
      census.emissiveTriangles += scene.model.trianglesPerMaterial[i];
    }
  plan.lights = d.lights;
  for (const LightDesc& l : d.lights) census.sceneLights.push_back(lightTypeName(l.type));

  EnvironmentPlan& env = plan.environment;
  env = EnvironmentPlan();
  if (plan.studio) {
    plan.lights.push_back(studioKeyLight(scene));
    census.studioKey = true;
    env.kind = EnvironmentPlan::Kind::Uniform;
    env.radiance = Vec3f(kStudioSky);
    diagnostics.warn(
        fmt::format("the model has no emitters (no Ke) and no scene file: lighting it with the "
                    "default studio (a sky of radiance {}, a soft key light above the camera's "
                    "left and a grey ground; README, Bare OBJs)",
                    kStudioSky),
        "default-light");
    env.summary = fmt::format(
        "studio: uniform sky {}, quad key light (irradiance {} at the model), grey ground "
        "(albedo {})",
        kStudioSky, kStudioKeyIrradiance, kStudioGroundAlbedo);
  } else if (d.environment.given && !d.environment.map.empty()) {
    env.kind = EnvironmentPlan::Kind::Map;
    const std::string error = Environment::fromMap(d.environment.map, d.environment.intensity,
                                                   d.environment.rotation, env.map);
    if (!env.map.active()) {
      diagnostics.warn(d.environment.mapAt.file, d.environment.mapAt.line, 0,
                       error + " (rendering with a black environment)", "environment");
      env.summary = "none (map unreadable)";
    } else {
      env.summary = fmt::format("map {} ({}x{}), intensity {}, rotation {} deg",
                                d.environment.map.string(), env.map.mapWidth(), env.map.mapHeight(),
                                d.environment.intensity, d.environment.rotation);
    }
  } else if (d.environment.given && d.environment.color) {
    env.kind = EnvironmentPlan::Kind::Uniform;
    env.radiance = *d.environment.color * d.environment.intensity;
    env.summary = fmt::format("uniform radiance {}", formatColor(env.radiance));
  } else if (!anyEmitter) {
    env.kind = EnvironmentPlan::Kind::Uniform;
    env.radiance = Vec3f(1.0f);
    env.isDefault = true;
    diagnostics.warn(
        "the scene has no emitters (no Ke, no [[light]], no [environment]): lighting it with a "
        "uniform white environment of radiance 1",
        "default-light");
    env.summary = "uniform radiance 1 (default: no emitters)";
  } else {
    env.summary = "none (black)";
  }
  census.environment = env.summary;

  // The camera frames the model (displaced, without the studio's ground); the lights see
  // everything.
  Bounds3f bounds = scene.model.bounds;
  if (scene.displaced) {
    const TriangleMesh& m = scene.displacedMesh;
    for (size_t t = 0; t < m.triangleCount(); ++t)
      if (m.materialIds[t] != scene.groundMaterial)
        for (int k = 0; k < 3; ++k) bounds.extend(m.positions[m.indices[3 * t + k]]);
  }
  plan.framed = bounds;
  plan.camera = makeCamera(d.camera, bounds, d.render.width, d.render.height, scene.autoView);
  if (d.camera.from)
    plan.cameraWhy = d.sceneFile.empty() ? "camera.from (--set)" : "from the scene file";
  else
    plan.cameraWhy = fmt::format("auto camera: up {} ({}); {} view", axisName(scene.autoView.up),
                                 scene.autoView.upReason, scene.autoView.viewReason);
}

void checkSupportedRange(const PreparedScene& scene) {
  const SceneDescription& d = scene.description;
  // The OBJ's own vertices were checked as they were read (loadModel names the line).
  if (scene.displaced)
    if (auto problem = checkGeometryRange(scene.displacedMesh.positions))
      throw LoadError(d.objPath.string() + ": after its disp maps, " + *problem);
  if (auto problem = checkPlacementRange(scene.plan.camera.origin, scene.plan.lights))
    throw LoadError((d.sceneFile.empty() ? d.objPath : d.sceneFile).string() + ": " + *problem);
}

void buildRender(PreparedScene& scene, Diagnostics& diagnostics) {
  planRender(scene, diagnostics, true);
  ScenePlan& plan = scene.plan;
  // Once the maps are registered, only maps applied at hits read texture coordinates, and
  // nothing in a render reads the face ids: without such maps both go before the BVH build,
  // which is the render's memory peak (12 + 4 bytes per triangle).
  // Anisotropic metal/rough lobes align with dP/du, which needs the texture coordinates too.
  bool anisotropic = false;
  for (const MaterialInterpretation& m : scene.interpretations)
    anisotropic |= m.params.pbr.enabled && m.params.pbr.anisotropic();
  if (!scene.textures->anyMaps() && !scene.displaced && !anisotropic) {
    TriangleMesh& mesh = scene.model.mesh;
    std::vector<int32_t>().swap(mesh.texcoordIndices);
    std::vector<Vec3f>().swap(mesh.texcoords);
    std::vector<uint32_t>().swap(mesh.faceIds);
  }
  if (!scene.keepObjectIds) {
    std::vector<uint32_t>().swap(scene.model.mesh.objectIds);
    std::vector<uint32_t>().swap(scene.displacedMesh.objectIds);
  }
  auto t0 = std::chrono::steady_clock::now();
  // A large mesh in Morton order (scene/mesh_layout.h), with the arrays the render does not
  // read gone and before the BVH, whose build this speeds up too.
  orderForLocality(scene.displaced ? scene.displacedMesh : scene.model.mesh);
  const SceneDescription& d = scene.description;
  std::vector<MaterialParams> params = std::move(plan.materials);
  plan.materials.clear();

  Environment env;
  switch (plan.environment.kind) {
    case EnvironmentPlan::Kind::Map:
      env = std::move(plan.environment.map);
      break;
    case EnvironmentPlan::Kind::Uniform:
      env = Environment::uniform(plan.environment.radiance);
      break;
    case EnvironmentPlan::Kind::None:
      break;
  }
  scene.environmentSummary = plan.environment.summary;
  checkSupportedRange(scene);
  Bounds3f everything = plan.framed;
  if (scene.studio)
    for (const Vec3f& p : scene.renderMesh().positions) everything.extend(p);
  scene.renderScene =
      buildRenderScene(scene.renderMesh(), std::move(params), everything, plan.lights,
                       std::move(env), plan.camera, scene.textures.get());
  scene.renderScene->classic = scene.policy == Policy::Classic;
  scene.renderScene->ambient = d.render.ambient;
  scene.buildSeconds = secondsSince(t0);
}

}  // namespace illum
