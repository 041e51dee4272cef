#include "app/golden_suite.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <ctime>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include "app/compare_files.h"
#include "app/read_roots.h"
#include "app/scene_setup.h"
#include "core/version.h"
#include "film/atomic_file.h"
#include "film/exr_io.h"
#include "integrators/renderer.h"

namespace fs = std::filesystem;

namespace illum {
namespace {

// Regions smaller than this are left to the per-pixel test; means darker than the floor count
// their change relative to it.
constexpr size_t kMinRegionPixels = 4;
constexpr double kRegionFloor = 1e-3;

std::string shellQuote(const std::string& a) {
  if (!a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                        "0123456789._-/=:,+") == std::string::npos)
    return a;
  std::string q = "'";
  for (char ch : a) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

std::string utcTime() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

std::string relativeFile(const std::string& file, const fs::path& base) {
  if (file.empty()) return file;
  std::error_code ec;
  const fs::path abs = fs::absolute(file, ec);
  const fs::path rel = abs.lexically_proximate(fs::absolute(base, ec));
  return rel.generic_string();
}

std::string writeNote(const fs::path& path, const Json& json) {
  const std::string text = json.dump();
  return detail::writeAtomically(path, "note", [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    return out ? std::string() : fmt::format("cannot write {}", path.string());
  });
}

void addReasons(const ImageComparison& c, GoldenVerdict& v) {
  if (!c.error.empty()) v.reasons.push_back(c.error);
  if (const auto& t = c.thresholds) {
    if (t->nonFinitePixels > 0)
      v.reasons.push_back(fmt::format("{} pixels hold NaN or Inf", t->nonFinitePixels));
    if (c.thresholdsCount && t->outcome != CompareOutcome::Pass &&
        t->outcome != CompareOutcome::NotComparable)
      v.reasons.push_back(fmt::format(
          "{}: {}", t->outcome == CompareOutcome::Warn ? "warning" : "thresholds", t->message));
  }
  if (c.flip && c.flipOutcome == CompareOutcome::Fail)
    v.reasons.push_back(
        fmt::format("ꟻLIP mean {:.4f} is over flip_fail {}", c.flip->mean, c.flipFail));
  if (c.statistical && c.statistical->outcome != CompareOutcome::Pass)
    v.reasons.push_back("statistical test: " + c.statistical->message);
}

void checkRegions(const GoldenCase& c, const ChannelImage& ref, const CaseRender& test,
                  GoldenVerdict& v) {
  const int ids = test.image.find("materialid");
  if (ids < 0 || std::isnan(c.regionTolerance)) return;
  int rc[3], tc[3];
  for (int k = 0; k < 3; ++k) {
    rc[k] = ref.find(std::string(1, "RGB"[k]));
    tc[k] = test.image.find(std::string(1, "RGB"[k]));
    if (rc[k] < 0 || tc[k] < 0) return;
  }
  if (ref.width != test.image.width || ref.height != test.image.height) return;
  struct Sums {
    size_t n = 0;
    double r[3] = {0, 0, 0}, t[3] = {0, 0, 0};
  };
  std::map<int, Sums> regions;
  for (size_t p = 0; p < ref.pixels(); ++p) {
    Sums& s = regions[int(test.image.planes[size_t(ids)][p])];
    bool finite = true;
    for (int k = 0; k < 3; ++k)
      finite = finite && std::isfinite(ref.planes[size_t(rc[k])][p]) &&
               std::isfinite(test.image.planes[size_t(tc[k])][p]);
    if (!finite) continue;  // counted by the per-pixel test
    ++s.n;
    for (int k = 0; k < 3; ++k) {
      s.r[k] += ref.planes[size_t(rc[k])][p];
      s.t[k] += test.image.planes[size_t(tc[k])][p];
    }
  }
  for (const auto& [id, s] : regions) {
    if (s.n < kMinRegionPixels) continue;
    RegionCheck r;
    r.material = id == 0                                      ? std::string("(background)")
                 : size_t(id - 1) < test.materialNames.size() ? test.materialNames[size_t(id - 1)]
                                                              : fmt::format("material {}", id - 1);
    r.pixels = s.n;
    int worst = 0;
    for (int k = 0; k < 3; ++k) {
      r.reference[k] = s.r[k] / double(s.n);
      r.test[k] = s.t[k] / double(s.n);
      const double change =
          std::abs(r.test[k] - r.reference[k]) / std::max(std::abs(r.reference[k]), kRegionFloor);
      if (change > r.relativeChange) r.relativeChange = change, worst = k;
    }
    r.failed = r.relativeChange > c.regionTolerance;
    v.worstRegionChange = std::max(v.worstRegionChange, r.relativeChange);
    if (r.failed) {
      v.outcome = worse(v.outcome, CompareOutcome::Fail);
      v.reasons.push_back(fmt::format(
          "region '{}' ({} pixels): mean {} changed by {:+.2f}% ({:.5g} -> {:.5g}), tolerance "
          "{:.2f}%",
          r.material, r.pixels, "RGB"[worst],
          100 * (r.test[worst] - r.reference[worst]) /
              std::max(std::abs(r.reference[worst]), kRegionFloor),
          r.reference[worst], r.test[worst], 100 * c.regionTolerance));
    }
    v.regions.push_back(r);
  }
}

FilmImage filmImageOf(const ChannelImage& image) {
  FilmImage f;
  f.region = {0, 0, image.width, image.height};
  f.rgba = rgbaFromChannelImage(image);
  for (int k = 0; k < image.channels(); ++k) {
    const std::string& n = image.names[size_t(k)];
    if (n != "R" && n != "G" && n != "B" && n != "A")
      f.planes.push_back({n, image.planes[size_t(k)]});
  }
  return f;
}

uint32_t testAovs(const GoldenCase& c) {
  if (c.mode == GoldenMode::Statistical) return aovBit(Aov::Variance) | aovBit(Aov::MaterialId);
  return aovBit(Aov::MaterialId);
}

void updateReference(const GoldenCase& c, int threads, GoldenCaseResult& r) {
  std::vector<std::string> sets = c.overrides;
  sets.insert(sets.end(), c.referenceOverrides.begin(), c.referenceOverrides.end());
  const uint32_t aovs = c.mode == GoldenMode::Statistical ? aovBit(Aov::Variance) : 0;
  r.render = renderGoldenScene(c.scene, sets, aovs, threads);
  if (!r.render.error.empty()) {
    r.error = r.render.error;
    return;
  }
  const std::string command = goldenRenderCommand(c, sets);
  ExrMetadata meta;
  meta.samplesPerPixel = r.render.spp;
  meta.renderTimeSeconds = float(r.render.seconds);
  meta.strings["software"] = std::string("illum ") + ILLUM_VERSION;
  meta.strings["illum/version"] = ILLUM_VERSION;
  meta.strings["illum/commandLine"] = command;
  meta.strings["illum/scene"] = relativeFile(c.scene.string(), c.folder);
  meta.strings["illum/seed"] = std::to_string(r.render.seed);
  meta.strings["illum/spp"] = std::to_string(r.render.spp);
  meta.strings["illum/threads"] = std::to_string(r.render.threads);
  meta.strings["illum/complete"] = "true";
  std::error_code ec;
  fs::create_directories(c.folder, ec);
  const FilmImage image = filmImageOf(r.render.image);
  if (std::string err = writeExr(c.reference, image, image.rgba.width, image.rgba.height, meta);
      !err.empty()) {
    r.error = err;
    return;
  }
  Json note = c.json.isObject() ? c.json : Json::object();
  if (!note.find("compare")) note["compare"] = defaultCompareJson(c.mode);
  Json warnings = Json::array();
  for (const std::string& w : r.render.warnings) warnings.push(w);
  note["warnings"] = warnings;
  Json gen = Json::object();
  gen["illum"] = ILLUM_VERSION;
  gen["command"] = command;
  gen["seed"] = double(r.render.seed);
  gen["spp"] = r.render.spp;
  gen["threads"] = r.render.threads;
  gen["render_seconds"] = std::round(r.render.seconds * 1000) / 1000;
  gen["date"] = utcTime();
  note["generated"] = gen;
  if (std::string err = writeNote(c.note, note); !err.empty()) {
    r.error = err;
    return;
  }
  r.spec.json = note;
  r.updated = true;
  r.verdict.reasons.push_back(fmt::format("reference written: {} ({} spp, seed {})",
                                          c.reference.string(), r.render.spp, r.render.seed));
  if (r.render.invalidSamples > 0) {
    r.verdict.outcome = CompareOutcome::Fail;
    r.verdict.reasons.push_back(
        fmt::format("{} samples were NaN/Inf: the reference is suspect", r.render.invalidSamples));
  }
}

}  // namespace

CaseRender renderGoldenScene(const fs::path& scenePath, const std::vector<std::string>& overrides,
                             uint32_t aovMask, int threads) {
  CaseRender out;
  PreparedScene scene;
  std::vector<std::string> sets = overrides;
  if (threads > 0) sets.push_back(fmt::format("render.threads={}", threads));
  Diagnostics diagnostics;
  try {
    scene.description = loadSceneDescription(scenePath, sets);
    const SceneDescription& d = scene.description;
    if (std::string problem = sceneObjOutside(d, {}); !problem.empty()) {
      out.error = problem;
      return out;
    }
    LoadOptions load;
    load.allowedRoots = sceneReadRoots(d, {});
    load.threads = d.render.threads;
    load.releaseObjBulkData = true;
    scene.keepObjectIds = aovMask & aovBit(Aov::ObjectId);
    loadPreparedScene(scene, load, diagnostics);
    if (std::string empty = emptySceneReason(scene, diagnostics); !empty.empty()) {
      out.error = empty;
      return out;
    }
    buildRender(scene, diagnostics);
  } catch (const std::exception& e) {
    out.error = fmt::format("cannot load {}: {}", scenePath.string(), e.what());
    return out;
  }
  RenderSettings settings = renderSettings(scene.description.render);
  settings.aovMask = aovMask;
  RenderStats stats;
  Film film;
  try {
    film = renderFilm(*scene.renderScene, settings, nullptr, &stats);
  } catch (const std::exception& e) {
    out.error = fmt::format("render failed: {}", e.what());
    return out;
  }
  const FilmImage image = film.resolve(aovMask);
  out.image = channelImageFromRgba(image.rgba, true);
  for (const auto& plane : image.planes) out.image.addChannel(plane.name, plane.values);
  out.spp = int(film.maxCount());
  out.image.samplesPerPixel = out.spp;
  out.seed = scene.description.render.seed;
  out.threads = stats.threads;
  out.seconds = stats.seconds;
  out.invalidSamples = stats.invalidSamples;
  for (const auto& m : scene.model.materials) out.materialNames.push_back(m.name);
  const fs::path base = scenePath.parent_path();
  for (Diagnostic d : diagnostics.all()) {
    if (d.severity == Severity::Note) continue;
    d.file = relativeFile(d.file, base);
    out.warnings.push_back(Diagnostics::format(d));
  }
  return out;
}

GoldenVerdict judgeGoldenCase(const GoldenCase& c, const ChannelImage& reference,
                              const CaseRender& test) {
  GoldenVerdict v;
  ComparisonOptions options = c.compare;
  for (const char* n : {"R", "G", "B", "A"})
    if (reference.find(n) >= 0) options.channels.push_back(n);
  v.comparison = compareImageSet(reference, nullptr, test.image, options);
  v.comparison.name = c.name;
  v.comparison.referencePath = c.reference.string();
  v.comparison.testPath = "(render of " + c.scene.string() + ")";
  v.outcome = v.comparison.outcome;
  addReasons(v.comparison, v);
  if (c.mode == GoldenMode::Threshold && v.outcome < CompareOutcome::NotComparable)
    checkRegions(c, reference, test, v);
  v.invalidSamples = test.invalidSamples;
  if (test.invalidSamples > 0) {
    v.outcome = worse(v.outcome, CompareOutcome::Fail);
    v.reasons.push_back(
        fmt::format("{} samples had NaN/Inf radiance (dropped by the film)", test.invalidSamples));
  }
  for (const std::string& w : test.warnings)
    if (std::find(c.knownWarnings.begin(), c.knownWarnings.end(), w) == c.knownWarnings.end())
      v.newWarnings.push_back(w);
  if (!v.newWarnings.empty()) {
    v.outcome = worse(v.outcome, CompareOutcome::Fail);
    for (const std::string& w : v.newWarnings) v.reasons.push_back("new warning: " + w);
  }
  return v;
}

std::vector<std::string> goldenTestSets(const GoldenCase& c) {
  std::vector<std::string> sets = c.overrides;
  if (c.mode != GoldenMode::Threshold) return sets;
  // (After the note's overrides: the reference's own settings win, README.)
  if (c.referenceSeed) sets.push_back(fmt::format("render.seed={}", *c.referenceSeed));
  if (c.referenceSpp) sets.push_back(fmt::format("render.spp={}", *c.referenceSpp));
  return sets;
}

std::string goldenRenderCommand(const GoldenCase& c, const std::vector<std::string>& sets) {
  std::string cmd = "illum render " + shellQuote(relativeFile(c.scene.string(), c.folder));
  for (const std::string& s : sets) cmd += " --set " + shellQuote(s);
  if (c.mode == GoldenMode::Statistical) cmd += " --aov variance";
  return cmd + " -o " + shellQuote(c.reference.filename().string());
}

GoldenCaseResult runGoldenCase(const GoldenCase& c, bool update, int threads, bool keepImages) {
  GoldenCaseResult r;
  r.spec = c;
  if (!c.error.empty()) {
    r.error = c.error;
    return r;
  }
  if (update) {
    updateReference(c, threads, r);
  } else if (std::string err = loadComparisonImage(c.reference, r.reference); !err.empty()) {
    r.error = err;
  } else {
    r.render = renderGoldenScene(c.scene, goldenTestSets(c), testAovs(c), threads);
    if (!r.render.error.empty())
      r.error = r.render.error;
    else
      r.verdict = judgeGoldenCase(c, r.reference, r.render);
  }
  if (!keepImages) {
    r.reference = ChannelImage{};
    r.render.image = ChannelImage{};
    r.verdict.comparison.statisticalReference.reset();
    if (r.verdict.comparison.flip) r.verdict.comparison.flip->errors.clear();
    if (r.verdict.comparison.statistical) r.verdict.comparison.statistical->failureMap.clear();
  }
  return r;
}

bool GoldenSuiteResult::passed() const {
  if (!error.empty()) return false;
  for (const auto& c : cases)
    if (c.outcome() >= CompareOutcome::Fail) return false;
  return true;
}

GoldenSuiteResult runGoldenSuite(const GoldenSuiteOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  GoldenSuiteResult result;
  std::vector<GoldenCase> cases = discoverGoldenCases(options.layout, options.update);
  if (!options.filter.empty()) {
    try {
      const std::regex re(options.filter, std::regex::ECMAScript);
      std::erase_if(cases, [&](const GoldenCase& c) { return !std::regex_search(c.name, re); });
    } catch (const std::regex_error& e) {
      result.error =
          fmt::format("--filter '{}' is not a regular expression: {}", options.filter, e.what());
      return result;
    }
  }
  const int jobs = std::max(1, std::min<int>(options.jobs, int(std::max<size_t>(1, cases.size()))));
  const int cores = options.threads > 0 ? options.threads
                                        : int(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = std::max(1, cores / jobs);
  result.jobs = jobs;
  result.cases.resize(cases.size());
  std::atomic<size_t> next{0};
  size_t done = 0;
  std::mutex mutex;
  auto worker = [&] {
    for (size_t i; (i = next.fetch_add(1)) < cases.size();) {
      GoldenCaseResult r = runGoldenCase(cases[i], options.update, threads, options.keepImages);
      std::lock_guard lock(mutex);
      result.cases[i] = std::move(r);
      ++done;
      if (options.onCase) options.onCase(result.cases[i], done, cases.size());
    }
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < jobs; ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace illum
