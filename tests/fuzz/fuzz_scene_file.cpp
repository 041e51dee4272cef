// The TOML scene reader (docs/scene-file.md), with --set overrides: the input's first file is
// scene.toml; an `@@ set` file holds one override (`key=value`) per line.
#include <stdexcept>

#include "fuzz_support.h"
#include "scene/scene_description.h"

namespace illum::fuzz {

int fuzzSceneFile(const uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const auto files = splitFiles(input, "scene.toml");
  std::vector<std::string> overrides;
  for (const InputFile& f : files) {
    if (f.name != "set") continue;
    size_t start = 0;
    while (start <= f.text.size()) {
      size_t eol = f.text.find('\n', start);
      if (eol == std::string_view::npos) eol = f.text.size();
      if (eol > start) overrides.emplace_back(f.text.substr(start, eol - start));
      start = eol + 1;
    }
  }
  const auto main = privateFolder().write(files);
  // The documented failures are SceneFileError (exit 2) and OverrideError (exit 1); anything
  // else escaping is a finding.
  try {
    SceneDescription d = loadSceneDescription(main, {});
    (void)d;
  } catch (const SceneFileError&) {
  }
  if (!overrides.empty()) {
    try {
      SceneDescription d = loadSceneDescription(main, overrides);
      (void)d;
    } catch (const SceneFileError&) {
    } catch (const OverrideError&) {
    }
  }
  return 0;
}

}  // namespace illum::fuzz

ILLUM_FUZZ_TARGET(fuzzSceneFile)
