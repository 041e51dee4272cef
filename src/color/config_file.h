// Which OpenColorIO config file illum uses, decided without OpenColorIO (the executable names it
// in every EXR but loads OCIO only for textures and previews; color/ocio_config.h loads it).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace illum {

struct ColorConfigFile {
  std::filesystem::path path;
  std::string source;  // the path, or "$OCIO=<path>"
};

// $OCIO when set and non-empty (returned even if it does not exist: the caller reports that,
// never falls back), else the first existing file of defaultColorConfigPaths(). Throws
// std::runtime_error listing the paths tried when none exists.
ColorConfigFile selectColorConfigFile();

// The candidate paths after $OCIO, in order: <exe dir>/../share/illum/ocio/config.ocio
// (installed layout), then the config in the source tree (compiled-in path).
std::vector<std::filesystem::path> defaultColorConfigPaths();

// The scene_linear role's colour space read from an OCIO config's text, when it is stated
// plainly: a top-level `roles:` block holding `scene_linear: NAME` and a `!<ColorSpace>` entry
// whose `name:` is exactly NAME (so NAME is the canonical name OCIO would report, not an
// alias). nullopt for anything less plain; the caller then asks OpenColorIO.
std::optional<std::string> sceneLinearFromConfigText(const std::string& text);

// The config's top-level `name:` (empty when it has none).
std::string configNameFromText(const std::string& text);

// How an EXR's illum/ocioConfig names the config: $OCIO's "$OCIO=<path>" with the config's name
// after it, or for the config illum ships just its name (e.g. "illum-cg-config-v1"), never a
// path that exists only on the machine that rendered.
std::string colorConfigLabel(const ColorConfigFile& file, const std::string& name);

}  // namespace illum
