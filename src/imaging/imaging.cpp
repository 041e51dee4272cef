#include "imaging/imaging.h"

#include <ImfTestFile.h>
#include <dlfcn.h>
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "color/config_file.h"
#include "film/exr_io.h"

namespace fs = std::filesystem;

namespace illum {
namespace {

std::atomic<const ImagingApi*> gModule{nullptr};  // set once, inside gOnce
std::once_flag gOnce;
std::string gLoadError;

// dlopen with RTLD_LOCAL: the module's symbols (one exported) never join the global scope.
// RTLD_NOW: a missing symbol fails here, with the loader's message, not mid-render.
const ImagingApi* loadModule(std::string* error) {
  std::string tried;
  for (const fs::path& p : imagingModulePaths()) {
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
    auto entry = reinterpret_cast<ImagingEntryFunction>(::dlsym(handle, kImagingEntryPoint));
    const ImagingApi* api = entry ? entry(kImagingAbiVersion, imagingFingerprint()) : nullptr;
    if (api) {  // never dlclose()d: OIIO keeps threads and caches until exit
      api->shareTemporaryFiles(temporaryFileRegistry());
      return api;
    }
    tried += fmt::format("\n  {}: {}", p.string(),
                         entry ? "built by another illum build (ABI or layout mismatch)"
                               : "not an illum imaging module");
    ::dlclose(handle);
  }
  *error = fmt::format(
      "cannot load the imaging module (textures, non-EXR images, previews, OpenColorIO); "
      "tried:{}",
      tried);
  return nullptr;
}

}  // namespace

std::vector<fs::path> imagingModulePaths() {
  std::vector<fs::path> paths;
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) paths.push_back((exe.parent_path() / ILLUM_IMAGING_RELATIVE_PATH).lexically_normal());
#ifdef ILLUM_IMAGING_BUILD_PATH
  if (fs::path build = ILLUM_IMAGING_BUILD_PATH; paths.empty() || paths.front() != build)
    paths.push_back(build);
#endif
  return paths;
}

namespace {
void loadOnce() {
  std::call_once(gOnce, [] { gModule = loadModule(&gLoadError); });
}
}  // namespace

const ImagingApi& imagingModule() {
  loadOnce();
  const ImagingApi* api = gModule.load();
  if (!api) throw std::runtime_error(gLoadError);
  return *api;
}

namespace {
// Joined at exit, so that the process never exits in the middle of a dlopen().
struct Preloader {
  std::thread thread;
  ~Preloader() {
    if (thread.joinable()) thread.join();
  }
};
Preloader gPreloader;
std::once_flag gPreloadOnce;
}  // namespace

void preloadImagingModule() {
  std::call_once(gPreloadOnce, [] {
    // While dlopen() binds the module's symbols (0.1-0.3 s) it holds the loader's lock, which
    // pthread_create() (its TLS) and TBB's start (it dlopen()s libtbbmalloc) wait for. So TBB
    // starts here and creates all its workers first: each task waits, briefly, until every
    // thread has one. Otherwise the render would wait for the whole load.
    const int n = tbb::this_task_arena::max_concurrency();
    std::atomic<int> arrived{0};
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(50);
    tbb::parallel_for(
        tbb::blocked_range<int>(0, n, 1),
        [&](const tbb::blocked_range<int>&) {
          ++arrived;
          while (arrived.load() < n && std::chrono::steady_clock::now() < until)
            std::this_thread::yield();
        },
        tbb::simple_partitioner());
    gPreloader.thread = std::thread(loadOnce);
  });
}

bool imagingModuleLoaded() { return gModule != nullptr; }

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
    return imagingModule().drawText(image, x, y, text, size, color, labelFont());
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
  if (std::string err = imagingModule().colorConfigIdentity(&id.source, &id.workingSpace);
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
      return imagingModule().colorConfigIdentity(&source, &working);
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
