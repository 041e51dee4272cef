// MTL reader (obj-mtl-spec.md §2, §4, §5): lossless into MtlLibrary, warnings with
// file:line:col, never aborts on a bad line.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "core/diagnostics.h"
#include "scene/mtl_data.h"

namespace illum {

// Parses MTL text. Spectral colours are recorded (file, factor) with rgb left at 0; call
// resolveSpectralColors to read the .rfl files and fill rgb. `firstLine` is the line number of
// the text's first line (an excerpt of a file keeps the file's numbers).
MtlLibrary parseMtlText(std::string_view text, std::string_view fileName, Diagnostics& diagnostics,
                        uint32_t firstLine = 1);

// Reads and parses a file. Throws LoadError (scene/model.h) if the file cannot be read. Spectral
// colours stay unresolved: resolveMtlAssets (scene/model.h) finds their files inside the allowed
// folders (§4.10, README's Security).
MtlLibrary parseMtlFile(const std::filesystem::path& path, Diagnostics& diagnostics);

// Where a spectral file was found: `path`, or empty with `why` it was not ("not found", outside
// the allowed folders, ...).
struct SpectralFile {
  std::string path;
  std::string why = "not found";
};

// For every `spectral` colour: find(file as written) says where it is. Sets spectralPath and rgb
// (linear Rec.709, §3; negatives clamped with a warning). Each file is read once, its warnings
// given once; a file that is missing or has no samples gives grey = factor and one warning.
void resolveSpectralColors(MtlLibrary& library,
                           const std::function<SpectralFile(const std::string&)>& find,
                           Diagnostics& diagnostics);

// Calls f for every texture map present in the material (classic, PBR, refl sphere and cube).
void forEachTextureMap(MtlMaterial& material, const std::function<void(TextureMap&)>& f);

// Parses the arguments of a texture statement (options before or after the file name, §2.7,
// §4.3). Exposed for tests; `args` are the tokens after the keyword.
bool parseTextureArgs(const std::vector<std::string_view>& args, TextureMap& map,
                      const std::function<void(std::string_view at, std::string msg)>& warn);

}  // namespace illum
