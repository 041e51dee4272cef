// MTL parser over one file, then the spectral colours it names resolved against the input's
// other files (`@@ NAME.rfl`, fuzz_support.h), then every texture map it holds visited.
#include "fuzz_support.h"
#include "scene/mtl_parser.h"

namespace illum::fuzz {

int fuzzMtl(const uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const auto files = splitFiles(input, "main.mtl");
  const auto main = privateFolder().write(files);
  const auto dir = main.parent_path();

  Diagnostics diagnostics;
  MtlLibrary library = parseMtlText(files[0].text, main.string(), diagnostics);
  resolveSpectralColors(
      library,
      [&](const std::string& name) {
        for (const InputFile& f : files)
          if (f.name == name) return SpectralFile{(dir / f.name).string()};
        return SpectralFile{};
      },
      diagnostics);
  size_t maps = 0;
  for (MtlMaterial& m : library.materials) forEachTextureMap(m, [&](TextureMap&) { ++maps; });
  (void)maps;
  return 0;
}

}  // namespace illum::fuzz

ILLUM_FUZZ_TARGET(fuzzMtl)
