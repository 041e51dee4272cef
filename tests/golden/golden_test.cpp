// Golden images: every reference_images/<name>/<name>.json names a scene, the overrides it is
// rendered with and the comparison thresholds; the scene is rendered and compared with
// reference_images/<name>/<name>.exr by `illum compare`'s own code.
//
// Regenerate references (and say why in the commit):
//   ILLUM_UPDATE_REFERENCES=1 ctest --test-dir build -R Golden
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "core/version.h"
#include "film/compare.h"
#include "film/exr_io.h"
#include "test_scene.h"

namespace illum {
namespace {

namespace fs = std::filesystem;

struct GoldenCase {
  std::string name;
  fs::path note, scene, reference;
  std::vector<std::string> overrides;
  CompareThresholds thresholds;
};

// The notes are small JSON files written by this test; a regex reader keeps the test free of a
// JSON dependency.
std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string jsonString(const std::string& text, const std::string& key) {
  std::smatch m;
  if (std::regex_search(text, m, std::regex("\"" + key + "\"\\s*:\\s*\"([^\"]*)\""))) return m[1];
  return {};
}

double jsonNumber(const std::string& text, const std::string& key, double fallback) {
  std::smatch m;
  if (std::regex_search(text, m, std::regex("\"" + key + "\"\\s*:\\s*([-+0-9.eE]+|\"inf\")")))
    return m[1] == "\"inf\"" ? INFINITY : std::stod(m[1]);
  return fallback;
}

std::vector<std::string> jsonStringArray(const std::string& text, const std::string& key) {
  std::vector<std::string> out;
  std::smatch m;
  if (!std::regex_search(text, m, std::regex("\"" + key + "\"\\s*:\\s*\\[([^\\]]*)\\]")))
    return out;
  std::string body = m[1];
  std::regex item("\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(body.begin(), body.end(), item); it != std::sregex_iterator();
       ++it)
    out.push_back((*it)[1]);
  return out;
}

std::vector<GoldenCase> discover() {
  std::vector<GoldenCase> cases;
  const fs::path root = fs::path(ILLUM_SOURCE_DIR) / "reference_images";
  if (!fs::exists(root)) return cases;
  for (const auto& entry : fs::directory_iterator(root)) {
    if (!entry.is_directory()) continue;
    GoldenCase c;
    c.name = entry.path().filename().string();
    c.note = entry.path() / (c.name + ".json");
    c.reference = entry.path() / (c.name + ".exr");
    if (!fs::exists(c.note)) continue;
    std::string text = readText(c.note);
    c.scene = fs::path(ILLUM_SOURCE_DIR) / jsonString(text, "scene");
    c.overrides = jsonStringArray(text, "overrides");
    c.thresholds.fail = jsonNumber(text, "fail", 0.02);
    c.thresholds.failPercent = jsonNumber(text, "failpercent", 0.5);
    c.thresholds.hardFail = jsonNumber(text, "hardfail", INFINITY);
    c.thresholds.warn = jsonNumber(text, "warn", c.thresholds.fail);
    c.thresholds.warnPercent = jsonNumber(text, "warnpercent", c.thresholds.failPercent);
    cases.push_back(c);
  }
  std::sort(cases.begin(), cases.end(),
            [](const GoldenCase& a, const GoldenCase& b) { return a.name < b.name; });
  return cases;
}

void updateNote(const GoldenCase& c, const RenderStats& stats) {
  std::string text = readText(c.note);
  std::smatch m;
  std::string generated = "\"generated\": {\"illum\": \"" + std::string(ILLUM_VERSION) +
                          "\", \"render_seconds\": " + std::to_string(stats.seconds) +
                          ", \"threads\": " + std::to_string(stats.threads) + "}";
  std::regex gen("\"generated\"\\s*:\\s*\\{[^}]*\\}");
  if (std::regex_search(text, m, gen)) text = std::regex_replace(text, gen, generated);
  std::ofstream(c.note) << text;
}

// Keeps ctest's test names short: the scene name instead of a byte dump.
void PrintTo(const GoldenCase& c, std::ostream* os) { *os << c.name; }

class Golden : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(Golden, MatchesReference) {
  const GoldenCase& c = GetParam();
  ASSERT_TRUE(fs::exists(c.scene)) << c.scene;
  auto out = testing::renderScene(c.scene, c.overrides);
  if (const char* update = std::getenv("ILLUM_UPDATE_REFERENCES"); update && *update == '1') {
    ExrMetadata meta;
    meta.strings["illum/version"] = ILLUM_VERSION;
    meta.strings["illum/scene"] = fs::relative(c.scene, ILLUM_SOURCE_DIR).string();
    std::string overrides;
    for (const auto& o : c.overrides) overrides += (overrides.empty() ? "" : " ") + o;
    meta.strings["illum/overrides"] = overrides;
    meta.samplesPerPixel = 1;
    ASSERT_EQ(writeExr(c.reference, out.image, meta), "");
    updateNote(c, out.stats);
    GTEST_SKIP() << "reference regenerated: " << c.reference;
  }
  ImageRGBA reference;
  ASSERT_EQ(readExr(c.reference, reference), "")
      << "missing reference; run with ILLUM_UPDATE_REFERENCES=1 to create it";
  CompareResult r = compareImages(reference, out.image, c.thresholds);
  EXPECT_EQ(r.outcome, CompareOutcome::Pass)
      << c.name << ": " << r.message << " (mean error " << r.meanError << ", max " << r.maxError
      << " at " << r.maxX << "," << r.maxY << ", " << r.failedPixels << " of " << r.totalPixels
      << " pixels over " << c.thresholds.fail << ")";
}

INSTANTIATE_TEST_SUITE_P(Scenes, Golden, ::testing::ValuesIn(discover()), [](const auto& info) {
  std::string n = info.param.name;
  for (char& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
});

}  // namespace
}  // namespace illum
