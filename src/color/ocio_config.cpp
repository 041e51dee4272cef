#include "color/ocio_config.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <system_error>

namespace OCIO = OCIO_NAMESPACE;
namespace fs = std::filesystem;

namespace illum {
namespace {

// Everything OCIO's default optimisation does except the fast pow/log/exp approximations: those
// are off by ~1e-4 relative, enough to move 8-bit preview values across a rounding boundary.
constexpr OCIO::OptimizationFlags kOptimization =
    OCIO::OptimizationFlags(OCIO::OPTIMIZATION_DEFAULT & ~OCIO::OPTIMIZATION_FAST_LOG_EXP_POW);

std::string colorSpaceList(const OCIO::ConstConfigRcPtr& config) {
  std::string list;
  for (int i = 0; i < config->getNumColorSpaces(); ++i) {
    if (i) list += ", ";
    list += fmt::format("\"{}\"", config->getColorSpaceNameByIndex(i));
  }
  return list;
}

std::string displayList(const OCIO::ConstConfigRcPtr& config) {
  std::string list;
  for (int i = 0; i < config->getNumDisplays(); ++i) {
    if (i) list += ", ";
    list += fmt::format("\"{}\"", config->getDisplay(i));
  }
  return list;
}

std::string viewList(const OCIO::ConstConfigRcPtr& config, const std::string& display) {
  std::string list;
  for (int i = 0; i < config->getNumViews(display.c_str()); ++i) {
    if (i) list += ", ";
    list += fmt::format("\"{}\"", config->getView(display.c_str(), i));
  }
  return list;
}

void requireColorSpace(const ColorConfig& cfg, const std::string& name) {
  if (!cfg.config) throw std::runtime_error("no OCIO config loaded");
  if (!cfg.config->getColorSpace(name.c_str()))
    throw std::runtime_error(fmt::format("unknown colour space \"{}\" in OCIO config {}; known: {}",
                                         name, cfg.source, colorSpaceList(cfg.config)));
}

}  // namespace

ColorConfig loadColorConfig(const fs::path& path, std::string source) {
  ColorConfig result;
  result.source = source.empty() ? path.string() : std::move(source);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw std::runtime_error(
        fmt::format("OCIO config {} does not exist or is not a file", result.source));
  try {
    result.config = OCIO::Config::CreateFromFile(path.c_str());
    result.config->validate();
  } catch (const std::exception& e) {
    throw std::runtime_error(
        fmt::format("cannot load OCIO config {}: {}", result.source, e.what()));
  }
  // A config without scene_linear would leave us guessing the working space.
  auto linear = result.config->getColorSpace(OCIO::ROLE_SCENE_LINEAR);
  if (!linear)
    throw std::runtime_error(
        fmt::format("OCIO config {} defines no scene_linear role", result.source));
  result.workingSpace = linear->getName();
  return result;
}

ColorConfig selectColorConfig() {
  ColorConfigFile file = selectColorConfigFile();
  return loadColorConfig(file.path, file.source);
}

const ColorConfig& colorConfig() {
  // Magic static: thread-safe, and a throwing initialiser is retried on the next call.
  static const ColorConfig config = selectColorConfig();
  return config;
}

void ColorProcessor::apply(float* pixels, size_t count, int channels) const {
  if (!cpu_ || count == 0) return;
  // PackedImageDesc takes long dimensions; treat the buffer as one row.
  OCIO::PackedImageDesc desc(pixels, long(count), 1, long(channels));
  cpu_->apply(desc);
}

ColorProcessor getProcessor(const ColorConfig& cfg, const std::string& src,
                            const std::string& dst) {
  requireColorSpace(cfg, src);
  requireColorSpace(cfg, dst);
  try {
    auto proc = cfg.config->getProcessor(src.c_str(), dst.c_str());
    return ColorProcessor(proc->getOptimizedCPUProcessor(kOptimization));
  } catch (const std::exception& e) {
    throw std::runtime_error(
        fmt::format("OCIO cannot convert \"{}\" to \"{}\": {}", src, dst, e.what()));
  }
}

ColorProcessor getProcessor(const std::string& src, const std::string& dst) {
  return getProcessor(colorConfig(), src, dst);
}

ColorProcessor getDisplayProcessor(const ColorConfig& cfg, const std::string& src,
                                   std::string display, std::string view) {
  requireColorSpace(cfg, src);
  const auto& config = cfg.config;
  if (display.empty()) display = config->getDefaultDisplay();
  bool known = false;
  for (int i = 0; i < config->getNumDisplays(); ++i)
    known = known || display == config->getDisplay(i);
  if (!known)
    throw std::runtime_error(fmt::format("unknown OCIO display \"{}\" in {}; available: {}",
                                         display, cfg.source, displayList(config)));
  if (view.empty()) view = config->getDefaultView(display.c_str());
  known = false;
  for (int i = 0; i < config->getNumViews(display.c_str()); ++i)
    known = known || view == config->getView(display.c_str(), i);
  if (!known)
    throw std::runtime_error(
        fmt::format("unknown OCIO view \"{}\" for display \"{}\"; available: {}", view, display,
                    viewList(config, display)));
  try {
    auto proc = config->getProcessor(src.c_str(), display.c_str(), view.c_str(),
                                     OCIO::TRANSFORM_DIR_FORWARD);
    return ColorProcessor(proc->getOptimizedCPUProcessor(kOptimization));
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("OCIO cannot build display transform {} -> {}/{}: {}", src,
                                         display, view, e.what()));
  }
}

std::string colorSpaceForFile(const ColorConfig& cfg, const std::string& path) {
  // File rules may name a role ("default"); callers want the colour space itself.
  const char* name = cfg.config->getColorSpaceFromFilepath(path.c_str());
  auto cs = cfg.config->getColorSpace(name);
  return cs ? cs->getName() : name;
}

bool isDataColorSpace(const ColorConfig& cfg, const std::string& name) {
  auto cs = cfg.config->getColorSpace(name.c_str());
  return cs && cs->isData();
}

}  // namespace illum
