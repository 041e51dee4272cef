// Which OpenColorIO config illum uses: $OCIO when set, else the config that ships in the project
// (config/ocio/config.ocio, installed next to the binary), because OCIO 2.1 has no built-in
// configs and its fallback "raw" config would silently skip every transform.
#pragma once

#include <OpenColorIO/OpenColorIO.h>

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "color/config_file.h"  // selectColorConfigFile(), defaultColorConfigPaths()

namespace illum {

struct ColorConfig {
  OCIO_NAMESPACE::ConstConfigRcPtr config;
  std::string source;        // path of the config, or "$OCIO=<path>"
  std::string workingSpace;  // name of the scene_linear role's colour space
};

// Loads once per process; throws std::runtime_error with a clear message if no usable config.
// Selection order: $OCIO (if set and non-empty; a config that fails to load is an error, not a
// silent fallback), then <exe dir>/../share/illum/ocio/config.ocio (installed layout), then the
// config in the source tree (compiled-in path).
const ColorConfig& colorConfig();

// The uncached pieces colorConfig() is made of, so the selection can be tested in one process.
// loadColorConfig: loads and validates one file; `source` defaults to the path. Throws
// std::runtime_error naming the path and OCIO's reason. The config must define scene_linear.
ColorConfig loadColorConfig(const std::filesystem::path& path, std::string source = {});
// Runs the selection order above right now (reads $OCIO each call).
ColorConfig selectColorConfig();

// A ready-to-run CPU transform. Copyable and cheap (shared OCIO processor); apply() is const and
// thread-safe, so one processor may be shared by all render threads.
class ColorProcessor {
 public:
  ColorProcessor() = default;
  explicit ColorProcessor(OCIO_NAMESPACE::ConstCPUProcessorRcPtr cpu) : cpu_(std::move(cpu)) {}

  bool valid() const { return cpu_ != nullptr; }
  bool isNoOp() const { return !cpu_ || cpu_->isNoOp(); }
  // In-place on `count` packed pixels of `channels` floats (3 = RGB, 4 = RGBA, alpha untouched).
  void apply(float* pixels, size_t count, int channels = 4) const;
  void applyRGB(float* rgb) const {
    if (cpu_) cpu_->applyRGB(rgb);
  }
  const OCIO_NAMESPACE::ConstCPUProcessorRcPtr& cpu() const { return cpu_; }

 private:
  OCIO_NAMESPACE::ConstCPUProcessorRcPtr cpu_;
};

// Colour space to colour space (names, aliases or roles such as "scene_linear", "data").
// Throws std::runtime_error listing the config's colour spaces when a name is unknown.
// Processors are built without OCIO's fast pow/log approximations, so they match the exact
// transfer functions to float precision.
ColorProcessor getProcessor(const ColorConfig& cfg, const std::string& src, const std::string& dst);
ColorProcessor getProcessor(const std::string& src, const std::string& dst);  // colorConfig()

// Colour space to display/view (empty display = the config's default display, empty view = that
// display's default view). Throws listing the available displays/views when one is unknown.
ColorProcessor getDisplayProcessor(const ColorConfig& cfg, const std::string& src,
                                   std::string display = {}, std::string view = {});

// The colour space a texture file should be read as, by the config's file rules.
std::string colorSpaceForFile(const ColorConfig& cfg, const std::string& path);
// Whether the named colour space holds non-colour data (no conversion must happen).
bool isDataColorSpace(const ColorConfig& cfg, const std::string& name);

}  // namespace illum
