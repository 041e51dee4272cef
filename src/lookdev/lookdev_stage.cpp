#include "lookdev/lookdev_stage.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "integrators/diffuse_kernel.h"
#include "integrators/materials.h"
#include "lookdev/studio_environment.h"
#include "scene/mtl_parser.h"
#include "texture/texture_cache.h"

namespace illum {

namespace {

ColorValue rgb(float r, float g, float b) {
  ColorValue c;
  c.rgb = c.written = Vec3f(r, g, b);
  return c;
}

// The stage's own materials: the ground's illum 10 shadow matte, an 18 % grey card and chrome.
std::vector<MtlMaterial> stageMaterials() {
  std::vector<MtlMaterial> m(kStageMaterialCount);
  m[0].name = "(default)";
  m[kStageBallMaterial].name = "(ball)";
  m[kStageGroundMaterial].name = "lookdev-ground";
  m[kStageGroundMaterial].illum = 10.0f;
  m[kStageGreyCardMaterial].name = "lookdev-grey-card";
  m[kStageGreyCardMaterial].illum = 1.0f;
  m[kStageGreyCardMaterial].Kd = rgb(0.18f, 0.18f, 0.18f);
  m[kStageGreyCardMaterial].Ka = rgb(0, 0, 0);
  m[kStageChromeMaterial].name = "lookdev-chrome";
  m[kStageChromeMaterial].Kd = rgb(0.95f, 0.95f, 0.95f);
  m[kStageChromeMaterial].Pm = 1.0f;
  m[kStageChromeMaterial].Pr = 0.0f;
  return m;
}

std::string optionsText(const TextureOptions& o) {
  return fmt::format("{}{}{}{}{}{} {} {} {} {} {} {} {} {} {} {} {} {} {} {} {}", o.blendu,
                     o.blendv, o.colorCorrection, o.clamp, o.imfchan ? o.imfchan : '-', o.texres,
                     o.bumpMultiplier, o.boost, o.mmBase, o.mmGain, o.offset.x, o.offset.y,
                     o.offset.z, o.scale.x, o.scale.y, o.scale.z, o.turbulence.x, o.turbulence.y,
                     o.turbulence.z, o.type, o.colorspace);
}

}  // namespace

std::string textureSignature(const MtlMaterial& material) {
  MtlMaterial copy = material;
  std::string s;
  forEachTextureMap(copy, [&](TextureMap& t) {
    s += t.keyword + '\n' + t.resolvedPath + '\n' + optionsText(t.options) + '\n';
  });
  return s;
}

CameraDesc stageCameraDesc(const StageOptions& options) {
  // Full view: the ball, its shadow and (with --check) the reference pair; close-up: the top
  // half of the ball, where the inset and the dish are.
  CameraDesc cam;
  const bool check = options.geometry.check;
  if (options.closeup) {
    cam.from = Vec3f(0.0f, 2.6f, 3.9f);
    cam.to = Vec3f(0.0f, 1.25f, 0.0f);
    cam.fov = 22.0f;
  } else {
    cam.from = Vec3f(0.0f, 2.3f, 5.0f);
    cam.to = Vec3f(0.0f, 0.88f, 0.0f);
    cam.fov = check ? 34.0f : 28.0f;
  }
  const float aspect = float(std::max(options.width, 1)) / float(std::max(options.height, 1));
  float tanY = std::tan(0.5f * cam.fov * kPi / 180.0f);
  bool widened = false;
  if (aspect < 1.0f) {  // a portrait cell: the square view's width
    tanY /= aspect;
    widened = true;
  }
  if (check) {
    // Each sphere's image spans, across and up the image, the planes through the eye that touch
    // it: its centre's angle off the axis, plus or minus asin(radius / distance) in that plane.
    constexpr float kMargin = 1.1f;
    const Vec3f from = *cam.from, forward = normalize(*cam.to - from);
    const Vec3f right = normalize(cross(forward, cam.up)), up = cross(right, forward);
    for (const float side : {-1.0f, 1.0f}) {
      const Vec3f d = Vec3f(side * kCheckBallX, kCheckBallRadius, kCheckBallZ) - from;
      const float z = dot(d, forward);
      auto extent = [&](float offset) {
        return std::tan(std::atan2(std::fabs(offset), z) +
                        std::asin(kCheckBallRadius / std::hypot(offset, z)));
      };
      const float need = kMargin * std::max(extent(dot(d, up)), extent(dot(d, right)) / aspect);
      if (need > tanY) {
        tanY = need;
        widened = true;
      }
    }
  }
  // Unchanged when nothing needs it: the square full view keeps exactly its 28 degrees.
  if (widened) cam.fov = 2.0f * std::atan(tanY) * 180.0f / kPi;
  return cam;
}

LookdevStage::LookdevStage(const StageOptions& options) : options_(options) {
  const CameraDesc cam = cameraDesc_ = stageCameraDesc(options);
  // The ball gets the segments its size on the image needs: at 512x512, 56 instead of a fixed
  // 128 keep the outline within a quarter pixel, and the mesh (10k triangles instead of 23k)
  // then fits the L2 cache and the BVH is shallower (bench/README.md).
  if (options_.geometry.detail <= 0)
    options_.geometry.detail = ballSegmentsForView(
        length(*cam.to - *cam.from), std::tan(0.5f * cam.fov * kPi / 180.0f), options.height);
  model_.objPath = "(lookdev stage)";
  model_.mesh = buildStageMesh(options_.geometry, &ballBounds_);
  model_.materials = stageMaterials();
  for (const Vec3f& p : model_.mesh.positions) allBounds_.extend(p);
  model_.bounds = allBounds_;
  model_.triangleCount = model_.faceCount = model_.mesh.triangleCount();
  model_.trianglesPerMaterial.assign(kStageMaterialCount, 0);
  model_.untexturedTrianglesPerMaterial.assign(kStageMaterialCount, 0);
  for (size_t t = 0; t < model_.mesh.triangleCount(); ++t) {
    const uint32_t m = model_.mesh.materialIds[t];
    ++model_.trianglesPerMaterial[m];
    if (model_.mesh.texcoordIndices[3 * t] < 0) ++model_.untexturedTrianglesPerMaterial[m];
  }
  for (size_t i = 0; i < model_.materials.size(); ++i)
    interpretations_.push_back(interpretMtl(mtlInputsOf(model_.materials[i]), options.policy));

  if (options.env.empty()) {
    environment_ = Environment::fromImage(makeStudioEnvironment(512), false, options.envIntensity,
                                          options.envRotation);
  } else {
    const std::string error =
        Environment::fromMap(options.env, options.envIntensity, options.envRotation, environment_);
    if (!environment_.active()) throw StageError(error);
  }

  camera_ = makeCamera(cam, allBounds_, options.width, options.height, AutoView{});
  buildBvh();
}

LookdevStage::~LookdevStage() = default;

std::string LookdevStage::environmentSummary() const {
  const std::string what = options_.env.empty() ? std::string(kStudioName) + " (generated)"
                                                : fmt::format("map {}", options_.env.string());
  return fmt::format("{} ({}x{}), intensity {}, rotation {} deg", what, environment_.mapWidth(),
                     environment_.mapHeight(), options_.envIntensity, options_.envRotation);
}

void LookdevStage::buildBvh() {
  const TriangleMesh& mesh = displacedActive_ ? displaced_ : model_.mesh;
  scene_ = buildRenderScene(mesh, shadingMaterials(interpretations_, textures_.get()), allBounds_,
                            {}, environment_, camera_, textures_.get());
  ++bvhBuilds_;
  refreshShading();
}

// Materials, light set and kernel choice from the current interpretations and environment;
// the BVH stays.
void LookdevStage::refreshShading() {
  RenderScene& s = *scene_;
  const TriangleMesh& mesh = *s.mesh;
  s.materials = shadingMaterials(interpretations_,
                                 textures_ && textures_->anyMaps() ? textures_.get() : nullptr);
  s.textures = textures_ && textures_->anyMaps() ? textures_.get() : nullptr;
  updateShadowModes(s);
  bool anyEmissive = false;
  for (const MaterialParams& m : s.materials) anyEmissive |= m.emissive();
  LightSetInputs in;
  in.positions = &mesh.positions;
  in.indices = &mesh.indices;
  if (anyEmissive) {
    in.triangleEmission.resize(mesh.triangleCount());
    for (size_t t = 0; t < mesh.triangleCount(); ++t) {
      const MaterialParams& m = s.materials[mesh.materialIds[t]];
      in.triangleEmission[t] = m.matte ? Vec3f(0.0f) : m.ke * m.d;
    }
  }
  in.environment = environment_;
  in.sceneBounds = allBounds_;
  s.lights = LightSet(std::move(in));
  s.classic = options_.policy == Policy::Classic;
  chooseKernelMaterials(s);
}

void LookdevStage::setMaterial(const MtlMaterial& material, Diagnostics& diagnostics,
                               bool reloadTextures, const std::string& libraryFile) {
  MtlMaterial m = material;
  model_.materials[kStageBallMaterial] = m;
  // The library the ball's material is from, so that the maps' warnings name its lines.
  model_.libraries.clear();
  if (!libraryFile.empty()) {
    MtlLibrary lib;
    lib.path = libraryFile;
    lib.materials = {m};
    model_.libraries.push_back(std::move(lib));
  }
  MaterialInterpretation interp = interpretMtl(mtlInputsOf(m), options_.policy);
  for (const auto& w : interp.warnings)
    diagnostics.warn(libraryFile, libraryFile.empty() ? 0 : int(m.loc.line), 0,
                     fmt::format("material '{}': {}", excerpt(m.name), w), "material-model");
  interpretations_[kStageBallMaterial] = std::move(interp);

  const std::string signature = textureSignature(m);
  bool rebuild = false;
  if (signature != textureSignature_ || reloadTextures || (!textures_ && !signature.empty())) {
    textures_.reset();
    if (!signature.empty()) {
      textures_ = std::make_unique<SceneTextures>();
      TextureSetOptions conversion;
      conversion.fastConversion = options_.fastTextureConversion;
      textures_->load(model_, diagnostics, options_.policy, conversion);
      ++textureLoads_;
      removeSupersededConversions();
    }
    textureSignature_ = signature;
    const bool displace = textures_ && textures_->anyDisplacement();
    if (displace) displaced_ = textures_->displace(model_.mesh, diagnostics);
    rebuild = displace || displacedActive_;
    displacedActive_ = displace;
  }
  if (rebuild)
    buildBvh();
  else
    refreshShading();
}

void LookdevStage::removeSupersededConversions() {
  // A map file saved again is converted again, under a new name (the cache is keyed by
  // content). The .tx this session converted for the file's previous content, which no map
  // uses any more, is removed at once, so that saving a 4K texture a hundred times under
  // --watch does not fill the cache with 16 MB files until its size limit (which keeps every
  // entry used in the last day) catches up. Entries other renders made, and those of maps
  // merely taken out of the MTL, are left alone.
  const TextureList& list = textures_->textures();
  std::set<std::string> inUse;
  for (size_t id = 0; id < list.size(); ++id) inUse.insert(list.info(int(id)).txPath);
  for (size_t id = 0; id < list.size(); ++id) {
    const TextureInfo& info = list.info(int(id));
    // (What the cache's name depends on besides the content: the file, its colour space.)
    const std::string key = info.resolvedPath + '\n' + info.colorspace;
    const auto it = convertedHere_.find(key);
    if (it != convertedHere_.end() && it->second != info.txPath && !inUse.count(it->second)) {
      std::error_code ec;
      std::filesystem::remove(txSumPath(it->second), ec);
      std::filesystem::remove(it->second, ec);
      ++removedConversions_;
    }
    if (info.converted)
      convertedHere_[key] = info.txPath;
    else if (it != convertedHere_.end() && it->second != info.txPath)
      convertedHere_.erase(it);
  }
}

std::string LookdevStage::reloadEnvironment() {
  if (options_.env.empty()) return {};
  Environment fresh;
  const std::string error =
      Environment::fromMap(options_.env, options_.envIntensity, options_.envRotation, fresh);
  if (!fresh.active())
    return error.empty() ? fmt::format("{}: an empty environment map", options_.env.string())
                         : error;
  environment_ = std::move(fresh);
  refreshShading();
  return {};
}

void LookdevStage::setEnvironmentRotation(float degrees) {
  options_.envRotation = degrees;
  environment_.setRotation(degrees);
  refreshShading();
}

}  // namespace illum
