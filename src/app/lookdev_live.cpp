#include "app/lookdev_live.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <fstream>
#include <future>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include "app/cli.h"
#include "app/json_stderr.h"
#include "app/lookdev_page.h"
#include "app/lookdev_session.h"
#include "app/output_checks.h"
#include "core/temp_files.h"
#include "core/version.h"
#include "imaging/imaging.h"
#include "scene/mtl_parser.h"

namespace illum {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\')
      out += '\\', out += char(c);
    else if (c == '\n')
      out += "\\n";
    else if (c < 0x20)
      out += fmt::format("\\u{:04x}", c);
    else
      out += char(c);
  }
  return out + "\"";
}

// What a file looked like when last read: changes are seen by size or modification time.
struct FileStamp {
  fs::path path;
  fs::file_time_type time{};
  uintmax_t size = 0;
  bool exists = false;
  static FileStamp of(const fs::path& p) {
    FileStamp s;
    s.path = p;
    std::error_code ec;
    s.time = fs::last_write_time(p, ec);
    s.exists = !ec;
    s.size = s.exists ? fs::file_size(p, ec) : 0;
    return s;
  }
  bool operator==(const FileStamp& o) const {
    return path == o.path && time == o.time && size == o.size && exists == o.exists;
  }
};

// Where a map that is not found would be found when it is saved again: its name relative to
// the MTL's folder and to each search path (the asset search's first candidates).
std::vector<fs::path> placesOfMissingMap(const TextureMap& map, const fs::path& library,
                                         const LoadOptions& load) {
  const fs::path folder = library.parent_path().empty() ? fs::path(".") : library.parent_path();
  std::vector<fs::path> places{folder / map.file};
  for (const fs::path& dir : load.searchPaths) places.push_back(dir / map.file);
  return places;
}

// What the page and the log show; guarded by LiveState::mutex.
struct LiveStatus {
  uint64_t version = 0;  // bumped at every written image and every error
  int pass = 0, passes = 0, spp = 0, sppTotal = 0;
  double seconds = 0, firstPassSeconds = 0;
  std::string material, parameters, error;
  int bvhBuilds = 0, textureLoads = 0;
  bool image = false;
};

struct LiveState {
  std::mutex mutex;
  std::condition_variable changed;  // status.version moved, or a file changed
  LiveStatus status;
  bool filesChanged = false;
  bool quit = false;
};

std::string statusJson(const LiveStatus& s) {
  return fmt::format(
      "{{\"version\":{},\"pass\":{},\"passes\":{},\"spp\":{},\"sppTotal\":{},\"seconds\":{:.4f},"
      "\"firstPassSeconds\":{:.4f},\"material\":{},\"parameters\":{},\"error\":{},"
      "\"bvhBuilds\":{},\"textureLoads\":{},\"image\":{}}}",
      s.version, s.pass, s.passes, s.spp, s.sppTotal, s.seconds, s.firstPassSeconds,
      jsonString(s.material), jsonString(s.parameters), jsonString(s.error), s.bvhBuilds,
      s.textureLoads, s.image ? "true" : "false");
}

std::string readBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Parser problems that make the MTL broken (not just unusual): syntax and misplaced
// statements. Missing textures and unknown statements render on.
bool brokenMtl(const Diagnostic& d) {
  return d.category == "mtl-syntax" || d.category == "mtl-before-newmtl";
}

}  // namespace

int runLookdevLive(const LookdevOptions& opt, const StageOptions& stageOpt, const LoadOptions& load,
                   const fs::path& output, const fs::path& preview) {
  if (!opt.sweeps.empty() || opt.turntable > 0) {
    std::cerr << "illum lookdev: error: --watch and --serve show one material: no --sweep or "
                 "--turntable\n";
    return kExitUsage;
  }
  if (opt.materials.size() > 1) {
    std::cerr << "illum lookdev: error: --watch and --serve show one material: give one "
                 "--material\n";
    return kExitUsage;
  }
  // The page shows the --preview file: browsers show PNG and JPEG, not TIFF (it was sent as
  // image/png and the page's image stayed broken).
  const std::string previewType = lowerExtension(preview);
  if (opt.serve >= 0 && previewType != ".png" && previewType != ".jpg" && previewType != ".jpeg") {
    std::cerr << fmt::format(
        "illum lookdev: error: --serve shows --preview {} in a browser: use .png or .jpg\n",
        printable(preview.string()));
    return kExitUsage;
  }
  const auto started = Clock::now();
  FileStamp envInUse = FileStamp::of(opt.env);  // the --env map the stage was given
  const std::unique_ptr<LookdevStage> stage = buildStage(stageOpt);
  if (!stage) return kExitLoad;
  const RenderSettings settings = lookdevSettings(opt);
  const std::vector<int> ends = passEnds(settings);
  LiveState state;
  GracefulInterrupt interrupt;
  std::atomic<bool> stop{false};

  // The files whose changes restart the render: the MTL, the material's maps, the environment.
  std::vector<FileStamp> stamps;
  std::mutex stampMutex;
  auto stampsOf = [&](const MtlMaterial* m) {
    std::vector<FileStamp> s{FileStamp::of(opt.library)};
    if (!opt.env.empty()) s.push_back(FileStamp::of(opt.env));
    if (m) {
      MtlMaterial copy = *m;
      forEachTextureMap(copy, [&](TextureMap& t) {
        if (!t.resolvedPath.empty())
          s.push_back(FileStamp::of(t.resolvedPath));
        else  // (watched too: the file saved again restarts the render with its map)
          for (const fs::path& p : placesOfMissingMap(t, opt.library, load))
            s.push_back(FileStamp::of(p));
      });
    }
    return s;
  };
  std::thread watcher([&] {
    while (true) {
      {
        std::unique_lock lock(state.mutex);
        if (state.quit) return;
      }
      if (interrupt.requested().load()) {
        std::lock_guard lock(state.mutex);
        state.quit = true;
        stop.store(true);
        state.changed.notify_all();
        return;
      }
      // Compared and flagged under stampMutex: the main loop resets the flag and takes new
      // stamps under it too, so a change is never flagged against stale stamps.
      {
        std::lock_guard stampLock(stampMutex);
        bool differs = false;
        for (const FileStamp& s : stamps) differs |= !(FileStamp::of(s.path) == s);
        std::lock_guard lock(state.mutex);
        if (differs && !state.filesChanged) {
          state.filesChanged = true;
          stop.store(true);
          state.changed.notify_all();
        }
      }
      // A few stat() calls: polling this often costs nothing measurable, and the detection
      // delay (5 ms on average) counts towards the 0.3 s from a save to the new first pass.
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });

  LiveServer* server = nullptr;
  const ImagingApi* api = nullptr;
  if (opt.serve >= 0) {
    LiveServerHandlers handlers;
    handlers.get = [&](const std::string& path) {
      HttpReply r;
      if (path == "/" || path == "/index.html") {
        r.contentType = "text/html; charset=utf-8";
        std::lock_guard lock(state.mutex);
        r.body = lookdevPageHtml(statusJson(state.status));
      } else if (path.rfind("/hold/", 0) == 0) {
        const int ms = std::clamp(std::atoi(path.c_str() + 6), 0, 20000);
        std::this_thread::sleep_for(std::chrono::milliseconds(ms));
        r.status = 204;
      } else if (path == "/state.json") {
        std::lock_guard lock(state.mutex);
        r.contentType = "application/json";
        r.body = statusJson(state.status);
      } else if (path == "/image.png") {  // (the route's name whatever the format)
        r.contentType = previewType == ".png" ? "image/png" : "image/jpeg";
        r.body = readBytes(preview);
        if (r.body.empty()) r.status = 404;
      } else {
        r.status = 404;
        r.body = "not found";
      }
      return r;
    };
    handlers.nextEvent = [&](uint64_t* version, int timeoutMs) {
      std::unique_lock lock(state.mutex);
      state.changed.wait_for(lock, std::chrono::milliseconds(timeoutMs),
                             [&] { return state.status.version != *version || state.quit; });
      if (state.status.version == *version) return std::string();
      *version = state.status.version;
      return statusJson(state.status);
    };
    std::string error;
    try {
      api = &imagingModule();
      server = api->startLiveServer(opt.bind, opt.serve, handlers, &error);
    } catch (const std::exception& e) {
      error = e.what();
    }
    if (!server) {
      {
        std::lock_guard lock(state.mutex);
        state.quit = true;
      }
      watcher.join();
      std::cerr << "illum lookdev: error: --serve: " << error << '\n';
      return kExitUsage;
    }
    // (An IPv6 address is written in brackets in a URL, RFC 3986 §3.2.2.)
    const bool ipv6 = opt.bind.find(':') != std::string::npos;
    const std::string url = fmt::format("http://{}{}{}:{}/", ipv6 ? "[" : "", opt.bind,
                                        ipv6 ? "]" : "", api->liveServerPort(server));
    if (jsonStderr()) {
      Json e = Json::object();
      e["event"] = "serving";
      e["url"] = url;
      emitEvent(e);
    } else {
      std::cerr << "illum lookdev: serving " << url << '\n';
    }
  }

  std::string materialName = opt.materials.empty() ? std::string() : opt.materials.front();
  int updates = 0;
  bool firstLoad = true;
  size_t warnings = 0;               // the material's, as last loaded
  std::vector<FileStamp> mapsInUse;  // its map files when the stage last read them
  Film film;                         // kept from render to render (Renderer::resetFilm)
  int rc = kExitOk;
  while (true) {
    FileStamp envSeen;
    {
      // Stamps before reading, so that an edit while it is read is seen.
      std::lock_guard stampLock(stampMutex);
      std::lock_guard lock(state.mutex);
      if (state.quit) break;
      state.filesChanged = false;
      stop.store(false);
      stamps = stampsOf(nullptr);
      if (!opt.env.empty()) envSeen = stamps[1];
    }
    // (Re)load the library. A broken one keeps the last good image and shows the errors.
    Diagnostics diagnostics;
    MaterialLibrary library;
    std::string error;  // the library cannot be read or has no such material
    const MtlMaterial* material = nullptr;
    try {
      library = loadMaterialLibrary(opt.library, load, diagnostics);
      material = findMaterial(library, materialName, &error);
      if (material) materialName = material->name;
    } catch (const LoadError& e) {
      error = printable(e.what());
    }
    // Before the first image there is none to keep: the one-shot command's message and exit.
    if (!error.empty() && firstLoad) {
      printDiagnostics(diagnostics);
      std::cerr << "illum lookdev: error: " << error << '\n';
      rc = kExitLoad;
      break;
    }
    for (const Diagnostic& d : diagnostics.all())
      if (brokenMtl(d)) error += (error.empty() ? "" : "\n") + Diagnostics::format(d);
    // A changed --env map is read again; one that cannot be read keeps the last image (and is
    // tried again at the next change).
    const bool mtlBroken = !error.empty();
    if (!mtlBroken && !opt.env.empty() && !(envSeen == envInUse)) {
      error = stage->reloadEnvironment();
      if (error.empty()) {
        envInUse = envSeen;
        if (!opt.quiet && jsonStderr()) {
          Json e = Json::object();
          e["event"] = "load";
          e["environment"] = opt.env;
          emitEvent(e);
        } else if (!opt.quiet) {
          std::cerr << fmt::format("illum lookdev: reloaded the environment map {}\n", opt.env);
        }
      }
    }
    std::vector<FileStamp> maps;  // the material's map files as they are now
    if (material) {               // and the maps it reads
      const std::vector<FileStamp> all = stampsOf(material);
      std::lock_guard lock(stampMutex);
      maps.assign(all.begin() + std::ptrdiff_t(stamps.size()), all.end());
      stamps.insert(stamps.end(), maps.begin(), maps.end());
    }
    const auto t0 = Clock::now();
    if (error.empty()) {
      const int bvhBefore = stage->bvhBuilds(), texturesBefore = stage->textureLoads(),
                removedBefore = stage->removedConversions();
      // A changed map file (same MTL text) registers the maps again; an edit of the material
      // alone keeps them (and a displaced ball's BVH): other map statements are seen by the
      // stage itself (LookdevStage::setMaterial compares the maps' signature).
      const bool mapFilesChanged = !firstLoad && maps != mapsInUse;
      stage->setMaterial(*material, diagnostics, mapFilesChanged, library.path.string());
      mapsInUse = maps;
      if (!opt.quiet) {
        printDiagnostics(diagnostics);
        const char* bvh = firstLoad                         ? "built"
                          : stage->bvhBuilds() == bvhBefore ? "kept"
                                                            : "rebuilt";
        const char* textures = stage->textureLoads() == texturesBefore ? "kept" : "reloaded";
        const int removed = stage->removedConversions() - removedBefore;
        if (jsonStderr() && firstLoad) {
          // (What is rendered, as the one-shot command's "start" says it.)
          Json e = Json::object();
          e["event"] = "start";
          e["command"] = "lookdev";
          e["version"] = ILLUM_VERSION;
          e["library"] = opt.library;
          e["live"] = opt.serve >= 0 ? "serve" : "watch";
          e["material"] = materialName;
          e["width"] = opt.width;
          e["height"] = opt.height;
          e["spp"] = opt.spp;
          e["seed"] = uint64_t(settings.seed);
          e["ball"] = ballShapeName(stageOpt.geometry.shape);
          e["environment"] = stage->environmentSummary();
          emitEvent(e);
        }
        if (jsonStderr()) {
          Json e = Json::object();
          e["event"] = "load";
          e["material"] = materialName;
          e["reload"] = !firstLoad;
          e["bvh_builds"] = stage->bvhBuilds();
          e["bvh"] = bvh;
          e["texture_loads"] = stage->textureLoads();
          e["textures"] = textures;
          e["tx_removed"] = removed;  // superseded conversions removed from the cache
          emitEvent(e);
        } else {
          std::cerr << fmt::format(
              "illum lookdev: {} '{}': BVH builds {} ({}), texture loads {} ({}){}\n",
              firstLoad ? "loaded" : "reloaded", materialName, stage->bvhBuilds(), bvh,
              stage->textureLoads(), textures,
              removed > 0 ? fmt::format("; {} superseded .tx removed from the cache", removed)
                          : std::string());
        }
      }
      warnings = diagnostics.warningCount();
      firstLoad = false;
    } else if (jsonStderr()) {
      // (One event: the errors as a list, not one message per line.)
      printDiagnostics(diagnostics);
      Json e = Json::object();
      e["event"] = "message";
      e["level"] = "error";
      e["text"] = fmt::format("illum lookdev: error: {}; {}",
                              mtlBroken ? "the MTL is broken" : "the environment map is broken",
                              firstLoad ? "no image yet" : "keeping the last image");
      Json lines = Json::array();
      for (size_t b = 0; b <= error.size();) {
        const size_t nl = std::min(error.find('\n', b), error.size());
        lines.push(error.substr(b, nl - b));
        b = nl + 1;
      }
      e["errors"] = lines;
      emitEvent(e);
    } else {
      std::cerr << fmt::format("illum lookdev: error: {}; {}:\n{}\n",
                               mtlBroken ? "the MTL is broken" : "the environment map is broken",
                               firstLoad ? "no image yet" : "keeping the last image", error);
    }
    if (!error.empty()) {  // (the page shows it, whatever stderr's form)
      std::lock_guard lock(state.mutex);
      state.status.error = error;
      ++state.status.version;
      state.changed.notify_all();
    }

    if (error.empty()) {
      {
        std::lock_guard lock(state.mutex);
        LiveStatus& s = state.status;
        s.material = materialName;
        s.parameters = library.blocks[size_t(material - library.library.materials.data())];
        s.error.clear();
        s.bvhBuilds = stage->bvhBuilds();
        s.textureLoads = stage->textureLoads();
        s.passes = int(ends.size());
        s.sppTotal = settings.spp;
      }
      Renderer renderer(stage->scene(), settings);
      renderer.resetFilm(film);
      bool restarted = false;
      for (size_t k = 0; k < ends.size(); ++k) {
        renderer.renderPass(film, ends[k], nullptr, &stop);
        if (stop.load()) {
          restarted = true;
          break;
        }
        const FilmImage image = film.resolve(settings.aovMask);
        const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        ExrMetadata meta = lookdevMetadata(opt, *stage, seconds);
        meta.samplesPerPixel = ends[k];
        meta.strings["illum/spp"] = std::to_string(ends[k]);
        meta.strings["illum/complete"] = k + 1 == ends.size() ? "true" : "false";
        // The EXR and the PNG side by side: each is its own atomic file, and libpng compresses
        // on one thread while OpenEXR's pool takes the other.
        PreviewRequest request;
        request.alpha = false;
        auto png = std::async(std::launch::async, [&] {
          return writePreviewImage(preview, displayComposite(image), request);
        });
        // (A pass the next one replaces: uncompressed, written sooner. The last is compressed.)
        ExrWriteOptions write;
        write.uncompressed = k + 1 < ends.size();
        std::string err = writeExr(output, image, opt.width, opt.height, meta, write);
        const std::string pngError = png.get();
        if (err.empty()) err = pngError;
        if (!err.empty()) {
          std::cerr << "illum lookdev: error: " << err << '\n';
          rc = kExitWrite;
          break;
        }
        std::lock_guard lock(state.mutex);
        LiveStatus& s = state.status;
        s.pass = int(k) + 1;
        s.spp = ends[k];
        s.seconds = seconds;
        if (!opt.quiet && jsonStderr()) {  // (text shows the first pass only)
          Json e = Json::object();
          e["event"] = "pass";
          e["pass"] = int(k) + 1;
          e["passes"] = int(ends.size());
          e["spp"] = ends[k];
          e["seconds"] = seconds;
          Json files = Json::array();
          files.push(output.string());
          files.push(preview.string());
          e["wrote"] = files;
          emitEvent(e);
        }
        if (k == 0) {
          s.firstPassSeconds = seconds;
          if (!opt.quiet && !jsonStderr())
            std::cerr << fmt::format(
                "illum lookdev: pass 1 ({} spp) after {:.3f} s ({:.3f} s since start)\n", ends[0],
                seconds, std::chrono::duration<double>(Clock::now() - started).count());
        }
        s.image = true;
        ++s.version;
        state.changed.notify_all();
      }
      if (rc != kExitOk) break;
      if (!restarted) {
        ++updates;
        const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        if (!opt.quiet && jsonStderr()) {
          Json e = Json::object();
          e["event"] = "summary";
          Json files = Json::array();
          files.push(output.string());
          files.push(preview.string());
          e["wrote"] = files;
          e["spp"] = settings.spp;
          e["seconds"] = seconds;
          e["threads"] = renderer.threads();
          e["warnings"] = uint64_t(warnings);
          e["updates"] = updates;
          emitEvent(e);
        } else if (!opt.quiet) {
          std::cerr << fmt::format("illum lookdev: wrote {} and {}: {} spp in {:.2f} s\n",
                                   output.string(), preview.string(), settings.spp, seconds);
        }
        if (opt.maxUpdates > 0 && updates >= opt.maxUpdates) break;
      } else if (!opt.quiet && jsonStderr()) {
        Json e = Json::object();
        e["event"] = "restart";
        e["reason"] = "a file changed";
        emitEvent(e);
      } else if (!opt.quiet) {
        std::cerr << "illum lookdev: a file changed: restarting\n";
      }
    }
    // Wait for the next change (a restart comes here with filesChanged already set).
    std::unique_lock lock(state.mutex);
    state.changed.wait(lock, [&] { return state.filesChanged || state.quit; });
  }
  {
    std::lock_guard lock(state.mutex);
    state.quit = true;
    state.changed.notify_all();
  }
  watcher.join();
  if (server) api->stopLiveServer(server);
  return rc;
}

}  // namespace illum
