// Which OpenColorIO config illum uses: $OCIO when set, else the config that ships in the project
// (config/ocio/config.ocio, installed next to the binary), because OCIO 2.1 has no built-in
// configs and its fallback "raw" config would silently skip every transform.
#pragma once

#include <OpenColorIO/OpenColorIO.h>

#include <string>

namespace illum {

struct ColorConfig {
  OCIO_NAMESPACE::ConstConfigRcPtr config;
  std::string source;          // path of the config, or "$OCIO=<path>"
  std::string workingSpace;    // name of the scene_linear role's colour space
};

// Loads once per process; throws std::runtime_error with a clear message if no usable config.
const ColorConfig& colorConfig();

}  // namespace illum
