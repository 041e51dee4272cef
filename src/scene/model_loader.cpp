// loadModel (scene/model.h): OBJ, its MTL libraries, asset search, materials, mesh.
#include <fmt/format.h>

#include <set>
#include <system_error>

#include "scene/asset_search.h"
#include "scene/mesh_builder.h"
#include "scene/model.h"
#include "scene/mtl_parser.h"
#include "scene/obj_parser.h"

namespace illum {
namespace fs = std::filesystem;

namespace {

std::vector<fs::path> withSearchPaths(std::vector<fs::path> dirs, const LoadOptions& options) {
  for (const auto& p : options.searchPaths)
    if (std::find(dirs.begin(), dirs.end(), p) == dirs.end()) dirs.push_back(p);
  return dirs;
}

fs::path directoryOf(const fs::path& file) {
  fs::path d = file.parent_path();
  return d.empty() ? fs::path(".") : d;
}

// Why a file that exists is not read (README, Security).
constexpr const char* kOutsideWhy =
    "lies outside the folders this scene may read (the scene file's, the OBJ's, the current "
    "directory and --search-path directories; --allow-outside lifts this)";

// Texture and spectral paths: MTL directory, OBJ directory, search paths (DESIGN.md §3).
void resolveLibraryAssets(MtlLibrary& lib, const fs::path& objDir, const LoadOptions& options,
                          AssetResolver& resolver, Diagnostics& diagnostics) {
  std::vector<fs::path> dirs = withSearchPaths({directoryOf(lib.path), objDir}, options);
  std::set<std::string> reported;
  for (MtlMaterial& m : lib.materials) {
    forEachTextureMap(m, [&](TextureMap& t) {
      auto found = resolver.findTexture(t.file, dirs);
      t.resolvedPath = found ? found->string() : std::string();
      if (found || !reported.insert(t.file).second) return;
      std::string why = !resolver.lastOutside().empty() ? kOutsideWhy
                        : isWavefrontTextureName(t.file)
                            ? "Wavefront texture files cannot be read and no image with the same "
                              "base name was found"
                            : "not found";
      diagnostics.warn(lib.path, int(t.loc.line), 0,
                       fmt::format("texture '{}' {}: map ignored", t.file, why), "texture-missing");
    });
  }
  resolveSpectralColors(
      lib,
      [&](const std::string& f) {
        auto p = resolver.find(f, dirs);
        return p ? p->string() : std::string();
      },
      diagnostics);
}

}  // namespace

Model loadModel(const fs::path& objPath, const LoadOptions& options, Diagnostics& diagnostics) {
  std::error_code ec;
  if (!fs::exists(objPath, ec))
    throw LoadError(fmt::format("OBJ file '{}' does not exist", objPath.string()));
  if (fs::is_directory(objPath, ec))
    throw LoadError(fmt::format("'{}' is a directory, not an OBJ file", objPath.string()));

  Model model;
  model.objPath = objPath;
  ObjParseOptions parse;
  parse.threads = options.threads;
  parse.storeFaces = options.buildMesh;
  model.obj = parseObjFile(objPath, diagnostics, parse);
  const std::string objName = objPath.string();
  const fs::path objDir = directoryOf(objPath);
  const std::vector<fs::path> mtlDirs = withSearchPaths({objDir}, options);
  AssetResolver resolver;
  resolver.confineTo(options.allowedRoots);

  // Libraries in mtllib order; each file once (§1.10, §5.20).
  std::set<fs::path> loaded;
  // The file an mtllib statement was written in (the OBJ, or a file it `call`s): its directory
  // is searched first, and it is the file named in warnings.
  auto sourceFile = [&](const ObjData::LibraryRef& ref) {
    return ref.loc.file < model.obj.files.size() ? model.obj.files[ref.loc.file] : objName;
  };
  auto dirsFor = [&](const ObjData::LibraryRef& ref) {
    if (ref.loc.file == 0 || ref.loc.file >= model.obj.files.size()) return mtlDirs;
    return withSearchPaths({directoryOf(model.obj.files[ref.loc.file]), objDir}, options);
  };
  auto load = [&](const fs::path& path, const ObjData::LibraryRef& ref) {
    fs::path key = fs::weakly_canonical(path, ec);
    if (ec) key = path;
    if (!loaded.insert(key).second) return;
    try {
      MtlLibrary lib = parseMtlFile(path, diagnostics);
      resolveLibraryAssets(lib, objDir, options, resolver, diagnostics);
      model.libraries.push_back(std::move(lib));
    } catch (const LoadError& e) {
      diagnostics.warn(sourceFile(ref), int(ref.loc.line), 0, e.what(), "mtl-missing");
    }
  };
  const auto& refs = model.obj.materialLibraries;
  for (size_t i = 0; i < refs.size();) {
    size_t j = i;
    while (j < refs.size() && refs[j].statement == refs[i].statement) ++j;
    // §4.10: (1) the whole remainder naming one existing file wins over splitting it.
    const std::string& whole = refs[i].wholeRemainder;
    if (j - i > 1 || whole != refs[i].name) {
      if (auto p = resolver.find(whole, dirsFor(refs[i]))) {
        load(*p, refs[i]);
        i = j;
        continue;
      }
    }
    for (; i < j; ++i) {
      if (auto p = resolver.find(refs[i].name, dirsFor(refs[i])))
        load(*p, refs[i]);
      else
        diagnostics.warn(
            sourceFile(refs[i]), int(refs[i].loc.line), 0,
            fmt::format("material library '{}' {}; its materials fall back "
                        "to the default",
                        refs[i].name, resolver.lastOutside().empty() ? "not found" : kOutsideWhy),
            "mtl-missing");
    }
  }

  // Materials: index 0 is the default white one (§1.10); then the used ones, first library
  // in order that defines the name.
  MtlMaterial fallback;
  fallback.name = "(default)";
  model.materials.push_back(fallback);
  MeshBuildOptions build;
  for (size_t k = 0; k < model.obj.materialNames.size(); ++k) {
    const std::string& name = model.obj.materialNames[k];
    SourceLoc loc =
        k < model.obj.materialNameLocs.size() ? model.obj.materialNameLocs[k] : SourceLoc{};
    const MtlMaterial* found = nullptr;
    const MtlLibrary* foundIn = nullptr;
    for (const MtlLibrary& lib : model.libraries) {
      for (const MtlMaterial& m : lib.materials) {
        if (m.name != name) continue;
        if (!found) {
          found = &m;
          foundIn = &lib;
        } else {
          diagnostics.warn(lib.path, int(m.loc.line), 0,
                           fmt::format("material '{}' is also defined in '{}', which comes first "
                                       "and wins",
                                       name, foundIn->path),
                           "mtl-duplicate");
        }
        break;
      }
    }
    if (!found) {
      diagnostics.warn(objName, int(loc.line), 0,
                       fmt::format("material '{}' is not defined in any library: default white "
                                   "material used",
                                   name),
                       "mtl-unknown-material");
      build.materialMap.push_back(0);
      continue;
    }
    build.materialMap.push_back(uint32_t(model.materials.size()));
    model.materials.push_back(*found);
  }

  FaceTotals totals = countFaces(model.obj, build, model.materials.size(),
                                 options.buildMesh ? nullptr : &model.bounds);
  model.faceCount = totals.faces;
  model.triangleCount = totals.triangles;
  model.trianglesPerMaterial = std::move(totals.trianglesPerMaterial);
  model.untexturedTrianglesPerMaterial = std::move(totals.untexturedTrianglesPerMaterial);
  if (options.buildMesh && options.releaseObjBulkData)
    model.mesh = buildTriangleMeshReleasing(model.obj, build, &model.bounds);
  else if (options.buildMesh)
    model.mesh = buildTriangleMesh(model.obj, build, &model.bounds);
  return model;
}

std::string libraryPathOf(const Model& model, const MtlMaterial& material) {
  for (const auto& lib : model.libraries)
    for (const auto& m : lib.materials)
      if (m.name == material.name) return lib.path;
  return {};
}

}  // namespace illum
