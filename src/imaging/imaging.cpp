#include "imaging/imaging.h"

#include <ImfTestFile.h>
#include <dlfcn.h>
#include <fmt/format.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "color/config_file.h"
#include "film/exr_io.h"
#include "film/png_file.h"

namespace fs = std::filesystem;

namespace illum {
namespace {

// Candidate paths of a module: <directory of the executable>/<relative> (the installed and the
// build-tree layout), then the module of the build tree this code was compiled in (test
// executables live elsewhere).
std::vector<fs::path> modulePaths(const char* relative, const char* buildPath) {
  std::vector<fs::path> paths;
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) paths.push_back((exe.parent_path() / relative).lexically_normal());
  if (fs::path build = buildPath; paths.empty() || paths.front() != build) paths.push_back(build);
  return paths;
}

// dlopen with RTLD_LOCAL: the module's symbols (one exported) never join the global scope.
// RTLD_NOW: a missing symbol fails here, with the loader's message, not mid-render. The entry
// point returns the table only to a caller of the same ABI and layouts.
template <typename Api, typename Entry>
const Api* loadModule(const std::vector<fs::path>& paths, const char* entryPoint,
                      uint32_t abiVersion, uint64_t fingerprint, const char* what,
                      std::string* error) {
  std::string tried;
  for (const fs::path& p : paths) {
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) {
      tried += fmt::format("\n  {}: no such file", p.string());
      continue;
    }
    void* handle = ::dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = ::dlerror();
      tried += fmt::format("\n  {}: {}", p.string(), why ? why : "cannot be loaded");
      continue;
    }
    auto entry = reinterpret_cast<Entry>(::dlsym(handle, entryPoint));
    const Api* api = entry ? entry(abiVersion, fingerprint) : nullptr;
    if (api) return api;  // never dlclose()d: OIIO keeps threads and caches until exit
    tried += fmt::format(
        "\n  {}: {}", p.string(),
        entry ? "built by another illum build (ABI or layout mismatch)" : "not an illum module");
    ::dlclose(handle);
  }
  *error = fmt::format("cannot load the {} module ({}); tried:{}",
                       fs::path(paths.back()).filename().string(), what, tried);
  return nullptr;
}

// One module, loaded on first use by `load` (thread-safe); throws its load error on every use
// when it could not be loaded.
template <typename Api>
struct ModuleSlot {
  std::atomic<const Api*> api{nullptr};  // set once, inside `once`
  std::once_flag once;
  std::string error;
  template <typename Load>
  const Api& get(Load load) {
    std::call_once(once, [&] { api = load(&error); });
    const Api* a = api.load();
    if (!a) throw std::runtime_error(error);
    return *a;
  }
};
ModuleSlot<ImagingApi> gImaging;
ModuleSlot<DisplayApi> gDisplay;

}  // namespace

std::vector<fs::path> imagingModulePaths() {
  return modulePaths(ILLUM_IMAGING_RELATIVE_PATH, ILLUM_IMAGING_BUILD_PATH);
}

const ImagingApi& imagingModule() {
  return gImaging.get([](std::string* error) {
    const ImagingApi* api = loadModule<ImagingApi, ImagingEntryFunction>(
        imagingModulePaths(), kImagingEntryPoint, kImagingAbiVersion, imagingFingerprint(),
        "textures, non-EXR images, previews other than PNG", error);
    if (api) api->shareTemporaryFiles(temporaryFileRegistry());
    return api;
  });
}

bool imagingModuleLoaded() { return gImaging.api != nullptr; }

const DisplayApi& displayModule() {
  return gDisplay.get([](std::string* error) {
    return loadModule<DisplayApi, DisplayEntryFunction>(
        modulePaths(ILLUM_DISPLAY_RELATIVE_PATH, ILLUM_DISPLAY_BUILD_PATH), kDisplayEntryPoint,
        kDisplayAbiVersion, displayFingerprint(), "PNG previews, OpenColorIO, labels", error);
  });
}

std::string readImage(const fs::path& path, ImageRGBA& image, ImageFileInfo* info) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return fmt::format("cannot read {}: no such file", path.string());
  if (!fs::is_regular_file(path, ec))
    return fmt::format("cannot read {}: not a regular file", path.string());
  std::string exrError;
  if (Imf::isOpenExrFile(path.c_str())) {
    // Most EXRs are RGB(A): OpenEXR alone reads them. Others (luminance-only, no R/G/B) go to
    // OIIO below, as every image did before; if it fails too, OpenEXR's reason is reported.
    ImageRGBA exr;
    exrError = readExr(path, exr);
    if (exrError.empty()) {
      image = std::move(exr);
      if (info) *info = ImageFileInfo{4, true};
      return {};
    }
  }
  std::string error;
  try {
    ImageFileInfo local;
    error = imagingModule().readImage(path, image, info ? info : &local);
  } catch (const std::exception& e) {
    error = fmt::format("cannot read {}: {}", path.string(), e.what());
  }
  return error.empty() || exrError.empty() ? error : exrError;
}

std::string writePreviewImage(const fs::path& path, const ImageRGBA& image,
                              const PreviewRequest& request) {
  try {
    // PNG through the light display module; other formats need OpenImageIO's.
    if (isPngPath(path)) return displayModule().writePngPreview(path, image, request);
    return imagingModule().writePreview(path, image, request);
  } catch (const std::exception& e) {
    return fmt::format("cannot write preview {}: {}", path.string(), e.what());
  }
}

std::string labelFont() {
  if (const char* f = std::getenv("ILLUM_FONT"); f && *f) return f;
  for (const char* path :
       {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/TTF/DejaVuSans.ttf"}) {
    std::error_code ec;
    if (fs::is_regular_file(path, ec)) return path;
  }
  return "DejaVuSans";
}

std::string drawText(ImageRGBA& image, int x, int y, const std::string& text, int size,
                     const Vec3f& color) {
  try {
    return displayModule().drawText(image, x, y, text, size, color, labelFont());
  } catch (const std::exception& e) {
    return fmt::format("cannot draw text: {}", e.what());
  }
}

namespace {

ColorConfigIdentity findColorConfigIdentity() {
  const ColorConfigFile file = selectColorConfigFile();
  std::error_code ec;
  if (!fs::is_regular_file(file.path, ec))
    throw std::runtime_error(
        fmt::format("OCIO config {} does not exist or is not a file", file.source));
  std::ifstream in(file.path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  const std::string label = colorConfigLabel(file, configNameFromText(text.str()));
  if (in && !in.bad())
    if (auto linear = sceneLinearFromConfigText(text.str())) return {label, *linear};
  // Not plain enough to read without OCIO (or unreadable): OCIO decides, and reports errors.
  ColorConfigIdentity id;
  if (std::string err = displayModule().colorConfigIdentity(&id.source, &id.workingSpace);
      !err.empty())
    throw std::runtime_error(err);
  id.source = label;
  return id;
}

}  // namespace

std::string checkColorConfig(bool throughOcio) {
  try {
    colorConfigIdentity();
    if (throughOcio) {
      std::string source, working;
      return displayModule().colorConfigIdentity(&source, &working);
    }
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

const ColorConfigIdentity& colorConfigIdentity() {
  // Magic static: thread-safe, and a throwing initialiser is retried on the next call.
  static const ColorConfigIdentity identity = findColorConfigIdentity();
  return identity;
}

}  // namespace illum
