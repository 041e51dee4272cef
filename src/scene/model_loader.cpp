// loadModel (scene/model.h): OBJ, its MTL libraries, asset search, materials, mesh.
#include <fmt/format.h>

#include <fstream>
#include <map>
#include <set>
#include <string_view>
#include <system_error>
#include <unordered_map>

#include "scene/asset_search.h"
#include "scene/freeform_surfaces.h"
#include "scene/mesh_builder.h"
#include "scene/model.h"
#include "scene/mtl_parser.h"
#include "scene/obj_parser.h"
#include "scene/supported_range.h"
#include "scene/text_encoding.h"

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

// Texture and spectral paths: MTL directory, OBJ directory, search paths (DESIGN.md §3).
void resolveLibraryAssets(MtlLibrary& lib, const fs::path& objDir, const LoadOptions& options,
                          AssetResolver& resolver, Diagnostics& diagnostics) {
  std::vector<fs::path> dirs = withSearchPaths({directoryOf(lib.path), objDir}, options);
  std::set<std::string> reported;
  for (MtlMaterial& m : lib.materials) {
    forEachTextureMap(m, [&](TextureMap& t) {
      auto found = resolver.findTexture(t.file, dirs);
      t.resolvedPath = found ? found->string() : std::string();
      if (!reported.insert(t.file).second) return;
      if (found && isWavefrontTextureName(t.file))  // (§2.6 RI: a convenience, said aloud)
        diagnostics.warn(lib.path, int(t.loc.line), 0,
                         fmt::format("texture '{}' is a Wavefront texture file, which cannot be "
                                     "read: '{}' (same base name) is used instead",
                                     quotedPath(t.file), quotedPath(found->filename().string())),
                         "texture-substituted");
      if (found) return;
      std::string why = !resolver.lastOutside().empty() || !resolver.lastNotFile().empty()
                            ? resolver.whyNotFound()
                        : isWavefrontTextureName(t.file)
                            ? "is a Wavefront texture file, which cannot be read, and no image "
                              "with the same base name was found"
                            : "not found";
      diagnostics.warn(lib.path, int(t.loc.line), 0,
                       fmt::format("texture '{}' {}: map ignored", quotedPath(t.file), why),
                       "texture-missing");
    });
  }
  resolveSpectralColors(
      lib,
      [&](const std::string& f) {
        auto p = resolver.find(f, dirs);
        return p ? SpectralFile{p->string()} : SpectralFile{{}, resolver.whyNotFound()};
      },
      diagnostics);
}

}  // namespace

void resolveMtlAssets(MtlLibrary& library, const LoadOptions& options, Diagnostics& diagnostics) {
  AssetResolver resolver;
  resolver.confineTo(options.allowedRoots);
  resolveLibraryAssets(library, directoryOf(library.path), options, resolver, diagnostics);
}

static std::string wideEncodingOf(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return {};  // a FIFO would block; the parser refuses it
  std::ifstream in(path, std::ios::binary);
  char b[64] = {};
  in.read(b, sizeof b);
  return wideEncodingOfText(std::string_view(b, size_t(in.gcount())));
}

// Whether the file's lines end in CR alone (classic Mac OS): its first 64 KiB hold two CRs or
// more and no LF. OBJ lines end in LF or CR LF (obj-mtl-spec.md §1.1); read as such, the file
// is one line that names nothing.
static bool crOnlyLineEnds(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  std::ifstream in(path, std::ios::binary);
  std::string head(size_t(1) << 16, '\0');
  in.read(head.data(), std::streamsize(head.size()));
  head.resize(size_t(in.gcount()));
  return head.find('\n') == std::string::npos && std::count(head.begin(), head.end(), '\r') >= 2;
}

Model loadModel(const fs::path& objPath, const LoadOptions& options, Diagnostics& diagnostics) {
  std::error_code ec;
  if (!fs::exists(objPath, ec))
    throw LoadError(fmt::format("OBJ file '{}' does not exist", objPath.string()));
  if (fs::is_directory(objPath, ec))
    throw LoadError(fmt::format("'{}' is a directory, not an OBJ file", objPath.string()));

  if (const std::string wide = wideEncodingOf(objPath); !wide.empty()) {
    // "UTF-16 little-endian ..." -> iconv's name "UTF-16LE".
    throw LoadError(fmt::format("'{}' is {}", objPath.string(), wideEncodingAdvice(wide, "OBJ")));
  }
  if (crOnlyLineEnds(objPath))
    throw LoadError(
        fmt::format("'{}' ends its lines with CR alone (classic Mac OS); OBJ lines end in LF or "
                    "CR LF: convert it, e.g. tr '\\r' '\\n' < in.obj > out.obj",
                    objPath.string()));
  Model model;
  model.objPath = objPath;
  ObjParseOptions parse;
  parse.threads = options.threads;
  parse.storeFaces = options.buildMesh;
  parse.recordCountedTriangles = options.recordCountedTriangles;
  parse.allowedRoots = options.allowedRoots;
  model.obj = parseObjFile(objPath, diagnostics, parse);
  const std::string objName = objPath.string();
  // README, Security: coordinates beyond the supported range are a load error, at their line.
  if (const auto& far = model.obj.firstFarVertex)
    throw LoadError(fmt::format("{}:{}: {}", model.obj.files[far->loc.file], far->loc.line,
                                vertexOutOfRange(far->index + 1, far->position)));
  // Free-form surfaces become faces of their own state before anything counts the faces.
  model.freeForm = tessellateSurfaces(model.obj, diagnostics);
  const fs::path objDir = directoryOf(objPath);
  const std::vector<fs::path> mtlDirs = withSearchPaths({objDir}, options);
  AssetResolver resolver;
  resolver.confineTo(options.allowedRoots);

  // Libraries in mtllib order; each file once (§1.10, §5.20).
  std::map<fs::path, std::string> loaded;  // canonical path -> Model::libraries' path
  // The file a statement was written in (the OBJ, or a file it `call`s): the file named in its
  // warnings; for an mtllib, its directory is searched first.
  auto fileOf = [&](const SourceLoc& loc) {
    return loc.file < model.obj.files.size() ? model.obj.files[loc.file] : objName;
  };
  auto sourceFile = [&](const ObjData::LibraryRef& ref) { return fileOf(ref.loc); };
  auto dirsFor = [&](const ObjData::LibraryRef& ref) {
    if (ref.loc.file == 0 || ref.loc.file >= model.obj.files.size()) return mtlDirs;
    return withSearchPaths({directoryOf(model.obj.files[ref.loc.file]), objDir}, options);
  };
  // Loads the library at `path` unless it was already; returns the path of the library loaded
  // from that file ("" when it could not be read).
  auto load = [&](const fs::path& path, const ObjData::LibraryRef& ref) -> std::string {
    fs::path key = fs::weakly_canonical(path, ec);
    if (ec) key = path;
    auto [it, first] = loaded.try_emplace(key);
    if (!first) return it->second;
    if (const std::string wide = wideEncodingOf(path); !wide.empty()) {
      diagnostics.warn(sourceFile(ref), int(ref.loc.line), 0,
                       fmt::format("material library '{}' is {}; its materials fall back to "
                                   "the default",
                                   quotedPath(path.string()), wideEncodingAdvice(wide, "MTL")),
                       "mtl-encoding");
      return it->second;
    }
    try {
      MtlLibrary lib = parseMtlFile(path, diagnostics);
      resolveLibraryAssets(lib, objDir, options, resolver, diagnostics);
      it->second = lib.path;
      model.libraries.push_back(std::move(lib));
    } catch (const LoadError& e) {
      diagnostics.warn(sourceFile(ref), int(ref.loc.line), 0, e.what(), "mtl-missing");
    }
    return it->second;
  };
  const auto& refs = model.obj.materialLibraries;
  for (size_t i = 0; i < refs.size();) {
    size_t j = i;
    while (j < refs.size() && refs[j].statement == refs[i].statement) ++j;
    // §4.10: (1) the whole remainder naming one existing file wins over splitting it.
    const std::string& whole = refs[i].wholeRemainder;
    if (j - i > 1 || whole != refs[i].name) {
      if (auto p = resolver.find(whole, dirsFor(refs[i]))) {
        model.libraryUses.push_back({whole, refs[i].loc, load(*p, refs[i])});
        i = j;
        continue;
      }
    }
    for (; i < j; ++i) {
      auto p = resolver.find(refs[i].name, dirsFor(refs[i]));
      model.libraryUses.push_back({refs[i].name, refs[i].loc, p ? load(*p, refs[i]) : ""});
      if (!p)
        diagnostics.warn(sourceFile(refs[i]), int(refs[i].loc.line), 0,
                         fmt::format("material library '{}' {}; its materials fall back "
                                     "to the default",
                                     quotedPath(refs[i].name), resolver.whyNotFound()),
                         "mtl-missing");
    }
  }

  if (options.implicitLibrary) {
    const std::string name = objPath.stem().string() + ".mtl";
    if (auto p = resolver.find(name, {objDir}); p && fs::is_regular_file(*p, ec))
      load(*p, ObjData::LibraryRef{});
  }

  // Materials: index 0 is the default white one (§1.10); then the used ones, first library
  // in order that defines the name.
  MtlMaterial fallback;
  fallback.name = "(default)";
  model.materials.push_back(fallback);
  model.materialLibrary.push_back(-1);
  // Each name's first definition in every library that defines it, in library order: one
  // table for all the used names (a search of every library per name was quadratic, 30,000
  // materials took 9 s).
  struct Definition {
    uint32_t library, material;
  };
  std::unordered_map<std::string_view, std::vector<Definition>> definitions;
  for (size_t l = 0; l < model.libraries.size(); ++l) {
    const std::vector<MtlMaterial>& mats = model.libraries[l].materials;
    for (size_t m = 0; m < mats.size(); ++m) {
      std::vector<Definition>& d = definitions[mats[m].name];
      if (d.empty() || d.back().library != l) d.push_back({uint32_t(l), uint32_t(m)});
    }
  }
  MeshBuildOptions build;
  for (size_t k = 0; k < model.obj.materialNames.size(); ++k) {
    const std::string& name = model.obj.materialNames[k];
    SourceLoc loc =
        k < model.obj.materialNameLocs.size() ? model.obj.materialNameLocs[k] : SourceLoc{};
    const auto it = definitions.find(name);
    if (it == definitions.end()) {
      diagnostics.warn(fileOf(loc), int(loc.line), 0,
                       fmt::format("material '{}' is not defined in any library: default white "
                                   "material used",
                                   excerpt(name)),
                       "mtl-unknown-material");
      build.materialMap.push_back(0);
      continue;
    }
    const Definition& first = it->second.front();
    const MtlLibrary& foundIn = model.libraries[first.library];
    for (size_t d = 1; d < it->second.size(); ++d) {
      const MtlLibrary& lib = model.libraries[it->second[d].library];
      diagnostics.warn(lib.path, int(lib.materials[it->second[d].material].loc.line), 0,
                       fmt::format("material '{}' is also defined in '{}', which comes first "
                                   "and wins",
                                   excerpt(name), printable(foundIn.path)),
                       "mtl-duplicate");
    }
    build.materialMap.push_back(uint32_t(model.materials.size()));
    model.materials.push_back(foundIn.materials[first.material]);
    model.materialLibrary.push_back(int32_t(first.library));
  }

  FaceTotals totals = countFaces(model.obj, build, model.materials.size(),
                                 options.buildMesh ? nullptr : &model.bounds);
  model.faceCount = totals.faces;
  model.triangleCount = totals.triangles;
  model.trianglesPerMaterial = std::move(totals.trianglesPerMaterial);
  model.untexturedTrianglesPerMaterial = std::move(totals.untexturedTrianglesPerMaterial);
  size_t flips = 0;
  build.windingFlips = &flips;
  if (options.buildMesh && options.releaseObjBulkData)
    model.mesh = buildTriangleMeshReleasing(model.obj, build, &model.bounds);
  else if (options.buildMesh)
    model.mesh = buildTriangleMesh(model.obj, build, &model.bounds);
  if (flips > 0)
    diagnostics.warn(objName, 0, 0,
                     fmt::format("{} face(s) are wound against their vertex normals (clockwise "
                                 "seen from the side the normals point to): their orientation "
                                 "follows the normals (obj-mtl-spec.md §1.5, `f`)",
                                 flips),
                     "winding-against-normals");
  return model;
}

std::string libraryPathOf(const Model& model, const MtlMaterial& material) {
  // A material of model.materials: the library recorded when it was taken.
  const MtlMaterial* data = model.materials.data();
  if (&material >= data && &material < data + model.materials.size() &&
      model.materialLibrary.size() == model.materials.size()) {
    const int32_t l = model.materialLibrary[size_t(&material - data)];
    return l >= 0 && size_t(l) < model.libraries.size() ? model.libraries[size_t(l)].path
                                                        : std::string();
  }
  for (const auto& lib : model.libraries)
    for (const auto& m : lib.materials)
      if (m.name == material.name) return lib.path;
  return {};
}

}  // namespace illum
