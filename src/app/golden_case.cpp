#include "app/golden_case.h"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "app/number_checks.h"

namespace fs = std::filesystem;

namespace illum {
namespace {

std::string readText(const fs::path& p, std::string& text) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return fmt::format("cannot read {}", p.string());
  std::stringstream ss;
  ss << in.rdbuf();
  text = ss.str();
  return {};
}

// Subfolders of `dir`, sorted by name.
std::vector<fs::path> subfolders(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_directory(ec)) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

bool parseMode(const std::string& s, GoldenMode& out) {
  for (GoldenMode m : {GoldenMode::Threshold, GoldenMode::Statistical, GoldenMode::Flip})
    if (s == goldenModeName(m)) {
      out = m;
      return true;
    }
  return false;
}

// The compare keys a note may hold, and where each goes.
std::string applyCompareKey(const std::string& key, const Json& v, GoldenCase& c) {
  if (!v.isNumber()) return fmt::format("compare.{} must be a number", key);
  const double d = v.number();
  if (const NumberBounds b = compareBounds(key); !(d >= b.low && d <= b.high))
    return b.high == INFINITY
               ? fmt::format("compare.{} must be >= {}, not {}", key, b.low, d)
               : fmt::format("compare.{} must be in [{}, {}], not {}", key, b.low, b.high, d);
  CompareThresholds& t = c.compare.thresholds;
  if (key == "fail")
    t.fail = d;
  else if (key == "failrelative")
    t.failRelative = d;
  else if (key == "failpercent")
    t.failPercent = d;
  else if (key == "hardfail")
    t.hardFail = d;
  else if (key == "allowfailures")
    t.allowFailures = d > 0 ? size_t(d) : 0;
  else if (key == "warn")
    t.warn = d;
  else if (key == "warnrelative")
    t.warnRelative = d;
  else if (key == "warnpercent")
    t.warnPercent = d;
  else if (key == "hardwarn")
    t.hardWarn = d;
  else if (key == "regions")
    c.regionTolerance = d;
  else if (key == "flip_fail")
    c.compare.flipFail = d;
  else if (key == "alpha")
    c.compare.statisticalOptions.alpha = d;
  else if (key == "allowed_fraction")
    c.compare.statisticalOptions.allowedFailFraction = d;
  else
    return fmt::format(
        "unknown key compare.{} (fail, failrelative, failpercent, hardfail, allowfailures, warn, "
        "warnrelative, warnpercent, hardwarn, regions, flip_fail, alpha, allowed_fraction)",
        key);
  return {};
}

GoldenCase newCase(const std::string& name, const fs::path& folder, const fs::path& sceneRoot,
                   const fs::path& defaultScene) {
  GoldenCase c;
  c.name = name;
  c.folder = folder;
  c.sceneRoot = sceneRoot;
  c.scene = defaultScene;
  c.note = folder / (name + ".json");
  c.reference = folder / (name + ".exr");
  c.json = Json::object();
  return c;
}

// Reads the note when there is one and checks that what the case needs exists.
void finishCase(GoldenCase& c, bool update) {
  std::error_code ec;
  if (fs::exists(c.note, ec)) {
    if (std::string err = readGoldenNote(c); !err.empty()) c.error = err;
  } else {
    if (std::string err = readGoldenNote(c); !err.empty()) c.error = err;  // the defaults
    if (!update)
      c.error = fmt::format(
          "{} has no note {} (the tolerances and how the reference was made); run illum test "
          "--update to create it",
          c.folder.string(), c.note.filename().string());
  }
  if (!c.error.empty()) return;
  if (!fs::is_regular_file(c.scene, ec))
    c.error = fmt::format("no scene {}", c.scene.string());
  else if (!update && !fs::is_regular_file(c.reference, ec))
    c.error =
        fmt::format("no reference {}; run illum test --update to render it", c.reference.string());
}

}  // namespace

const char* goldenModeName(GoldenMode mode) {
  switch (mode) {
    case GoldenMode::Threshold:
      return "threshold";
    case GoldenMode::Statistical:
      return "statistical";
    case GoldenMode::Flip:
      return "flip";
  }
  return "?";
}

Json defaultCompareJson(GoldenMode mode) {
  Json j = Json::object();
  switch (mode) {
    case GoldenMode::Threshold:
      j["fail"] = 1e-4;
      j["failrelative"] = 0.01;
      j["failpercent"] = 0.02;
      j["hardfail"] = 0.5;
      j["warn"] = 0.0;
      j["warnpercent"] = 0.0;
      j["regions"] = 0.005;
      break;
    case GoldenMode::Statistical:
      j["alpha"] = 0.01;
      j["allowed_fraction"] = 0.0025;
      break;
    case GoldenMode::Flip:
      j["flip_fail"] = 0.05;
      break;
  }
  return j;
}

std::string readGoldenNote(GoldenCase& c) {
  std::error_code ec;
  if (fs::exists(c.note, ec)) {
    std::string text;
    if (std::string err = readText(c.note, text); !err.empty()) return err;
    Json j;
    if (std::string err = Json::parse(text, j); !err.empty())
      return fmt::format("{}: {}", c.note.string(), err);
    if (!j.isObject()) return fmt::format("{}: not a JSON object", c.note.string());
    c.json = std::move(j);
  }
  const Json& j = c.json;
  const auto bad = [&](const std::string& what) { return c.note.string() + ": " + what; };
  // A misspelt key ("warnigns", "mdoe") would otherwise leave its default in force unseen.
  static const char* const kKeys[] = {"mode",     "scene",   "overrides", "reference_overrides",
                                      "warnings", "compare", "why",       "regenerate",
                                      "generated"};
  for (const auto& [key, value] : j.members())
    if (std::find(std::begin(kKeys), std::end(kKeys), key) == std::end(kKeys))
      return bad(
          fmt::format("unknown key {} (mode, scene, overrides, reference_overrides, "
                      "warnings, compare, why, regenerate, generated)",
                      key));
  if (const Json* m = j.find("mode")) {
    if (!m->isString() || !parseMode(m->string(), c.mode))
      return bad("mode must be \"threshold\", \"statistical\" or \"flip\"");
  }
  if (const Json* s = j.find("scene")) {
    if (!s->isString() || s->string().empty()) return bad("scene must be a path");
    c.scene = c.sceneRoot / s->string();
  }
  // Lists of strings: a string or a number in their place was skipped, leaving the default in
  // force unseen ("overrides": "render.spp=512" rendered the scene's own spp).
  for (const char* key : {"overrides", "reference_overrides", "warnings"}) {
    const Json* list = j.find(key);
    if (!list) continue;
    bool strings = list->isArray();
    if (strings)
      for (const Json& item : list->items()) strings &= item.isString();
    if (!strings) return bad(fmt::format("{} must be a list of strings", key));
  }
  c.overrides = j.strings("overrides");
  c.referenceOverrides = j.strings("reference_overrides");
  c.knownWarnings = j.strings("warnings");
  if (const Json* gen = j.find("generated")) {
    // (Written by --update; threshold mode renders the test with the same seed and spp.)
    const Json* seed = gen->isObject() ? gen->find("seed") : nullptr;
    const Json* spp = gen->isObject() ? gen->find("spp") : nullptr;
    const auto whole = [](const Json* v, double lo, double hi) {
      return v && v->isNumber() && v->number() >= lo && v->number() <= hi &&
             v->number() == std::floor(v->number());
    };
    if (!gen->isObject() || (seed && !whole(seed, 0, 4294967295.0)) ||
        (spp && !whole(spp, 1, 16777216.0)))
      return bad("generated must be the object --update writes (seed and spp whole numbers)");
    if (seed) c.referenceSeed = uint32_t(seed->number());
    if (spp) c.referenceSpp = int(spp->number());
  }

  c.compare = ComparisonOptions{};
  c.compare.flip = true;  // for the report's map, and the verdict in flip mode
  c.compare.statistical = c.mode == GoldenMode::Statistical;
  c.compare.thresholdsCount = c.mode == GoldenMode::Threshold;
  c.regionTolerance = NAN;
  // The mode's defaults first, then the note's own keys.
  const Json defaults = defaultCompareJson(c.mode);
  for (const auto& [key, value] : defaults.members()) applyCompareKey(key, value, c);
  if (const Json* cmp = j.find("compare")) {
    if (!cmp->isObject()) return bad("compare must be an object");
    for (const auto& [key, value] : cmp->members()) {
      if (std::string err = applyCompareKey(key, value, c); !err.empty()) return bad(err);
      // Thresholds given in another mode count there too.
      if (c.mode != GoldenMode::Threshold && key != "regions" && key != "flip_fail" &&
          key != "alpha" && key != "allowed_fraction")
        c.compare.thresholdsCount = true;
    }
  }
  return {};
}

std::vector<GoldenCase> discoverGoldenCases(const GoldenLayout& layout, bool update) {
  std::vector<GoldenCase> cases;
  std::error_code ec;
  for (const fs::path& dir : {layout.scenes, layout.references}) {
    if (dir.empty() || fs::is_directory(dir, ec)) continue;
    GoldenCase c;
    c.name = dir.string();
    c.error = fmt::format("no folder {}", dir.string());
    return {c};
  }
  if (!layout.split()) {
    for (const fs::path& dir : subfolders(layout.scenes)) {
      const std::string name = dir.filename().string();
      GoldenCase c = newCase(name, dir, dir, dir / (name + ".toml"));
      // A folder with none of the three files is not a case (shared assets, say).
      if (!fs::exists(c.scene, ec) && !fs::exists(c.note, ec) && !fs::exists(c.reference, ec))
        continue;
      finishCase(c, update);
      cases.push_back(std::move(c));
    }
    return cases;
  }
  std::set<fs::path> scenesUsed;
  for (const fs::path& dir : subfolders(layout.references)) {
    const std::string name = dir.filename().string();
    GoldenCase c = newCase(name, dir, layout.scenes, layout.scenes / name / (name + ".toml"));
    // A folder with none of the three files is not a case (references that other tests
    // compare against, such as reference_images/lookdev).
    if (!fs::exists(c.scene, ec) && !fs::exists(c.note, ec) && !fs::exists(c.reference, ec))
      continue;
    finishCase(c, update);
    scenesUsed.insert(fs::weakly_canonical(c.scene, ec));
    cases.push_back(std::move(c));
  }
  // Scenes that no reference renders: new cases with --update, else errors.
  for (const fs::path& dir : subfolders(layout.scenes)) {
    const std::string name = dir.filename().string();
    const fs::path scene = dir / (name + ".toml");
    if (!fs::is_regular_file(scene, ec) || scenesUsed.count(fs::weakly_canonical(scene, ec)) ||
        fs::exists(layout.references / name, ec))
      continue;
    GoldenCase c = newCase(name, layout.references / name, layout.scenes, scene);
    finishCase(c, update);
    if (!update)
      c.error = fmt::format("scene {} has no reference folder {}; run illum test --update",
                            scene.string(), c.folder.string());
    cases.push_back(std::move(c));
  }
  std::sort(cases.begin(), cases.end(),
            [](const GoldenCase& a, const GoldenCase& b) { return a.name < b.name; });
  return cases;
}

}  // namespace illum
