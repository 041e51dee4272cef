#include "app/html_report.h"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <set>
#include <sstream>

#include "app/golden_report.h"
#include "film/atomic_file.h"
#include "film/flip.h"
#include "imaging/imaging.h"

namespace fs = std::filesystem;

namespace illum {
namespace {

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t b0 = uint8_t(bytes[i]);
    const uint32_t b1 = i + 1 < bytes.size() ? uint8_t(bytes[i + 1]) : 0;
    const uint32_t b2 = i + 2 < bytes.size() ? uint8_t(bytes[i + 2]) : 0;
    const uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? k[v & 63] : '=';
  }
  return out;
}

// The image as a PNG data: URI; `view` "" is the OCIO config's default view (a tone-mapped
// scene-linear image), "Raw" writes display-referred values as they are.
std::string pngDataUri(const ImageRGBA& image, const std::string& view, std::string& error) {
  static std::atomic<int> counter{0};
  const fs::path tmp = fs::temp_directory_path() /
                       fmt::format("illum-report-{}-{}.png", ::getpid(), counter.fetch_add(1));
  PreviewRequest request;
  request.view = view;
  request.alpha = false;
  if (std::string err = writePreviewImage(tmp, image, request); !err.empty()) {
    error = err;
    return {};
  }
  std::ifstream in(tmp, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  std::error_code ec;
  fs::remove(tmp, ec);
  return "data:image/png;base64," + base64(ss.str());
}

// |reference - test| in R, G, B scaled so that the largest difference is white.
ImageRGBA differenceDisplay(const ImageRGBA& a, const ImageRGBA& b, double& gain) {
  ImageRGBA d;
  d.width = a.width, d.height = a.height;
  d.pixels.assign(a.pixels.size(), 0.0f);
  double largest = 0;
  for (size_t p = 0; p < a.pixels.size(); ++p)
    if (p % 4 != 3 && std::isfinite(a.pixels[p] - b.pixels[p]))
      largest = std::max(largest, double(std::abs(a.pixels[p] - b.pixels[p])));
  gain = largest > 0 ? 1.0 / largest : 1.0;
  for (size_t p = 0; p < a.pixels.size(); ++p) {
    if (p % 4 == 3) {
      d.pixels[p] = 1.0f;
      continue;
    }
    const float diff = std::abs(a.pixels[p] - b.pixels[p]);
    d.pixels[p] = std::isfinite(diff) ? float(std::min(1.0, diff * gain)) : 1.0f;
  }
  return d;
}

const char* verdictClass(const GoldenCaseResult& r) {
  switch (r.outcome()) {
    case CompareOutcome::Pass:
      return "pass";
    case CompareOutcome::Warn:
      return "warn";
    default:
      return "fail";
  }
}

const char* kStyle = R"(<style>
body { font-family: sans-serif; margin: 1.5em; background: #202124; color: #e8eaed; }
a { color: #8ab4f8; }
h1 { font-size: 1.4em; }
.verdict { padding: 0.1em 0.5em; border-radius: 0.3em; font-weight: bold; }
.pass { background: #1e5631; } .warn { background: #7a5c00; } .fail { background: #8b1a1a; }
.panels { display: flex; flex-wrap: wrap; gap: 1em; }
figure { margin: 0; } figcaption { font-size: 0.85em; color: #bdc1c6; }
img.pixelated { image-rendering: pixelated; }
.view { position: relative; display: inline-block; }
.view img { display: block; }
#slider-reference { position: absolute; left: 0; top: 0; }
table { border-collapse: collapse; margin: 0.5em 0; }
td, th { border: 1px solid #5f6368; padding: 0.2em 0.6em; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
pre { background: #303134; padding: 0.8em; overflow-x: auto; }
</style>
)";

// Flip: the button (or a hover, or the F key) swaps reference and test in one image; slider:
// the reference over the test, cut at the slider's position.
const char* kScript = R"(<script>
(function () {
  const flip = document.getElementById('flip-image');
  const button = document.getElementById('flip-button');
  const label = document.getElementById('flip-label');
  const sources = { reference: flip.dataset.reference, test: flip.dataset.test };
  let shown = 'reference';
  function show(which) {
    shown = which;
    flip.src = sources[which];
    label.textContent = which;
    button.textContent = which === 'reference' ? 'Show test' : 'Show reference';
  }
  button.addEventListener('click', function () { show(shown === 'reference' ? 'test' : 'reference'); });
  flip.addEventListener('mouseenter', function () { show('test'); });
  flip.addEventListener('mouseleave', function () { show('reference'); });
  document.addEventListener('keydown', function (e) {
    if (e.key === 'f' || e.key === 'F') button.click();
  });
  const slider = document.getElementById('slider-input');
  const top = document.getElementById('slider-reference');
  function cut() { top.style.clipPath = 'inset(0 ' + (100 - slider.value) + '% 0 0)'; }
  slider.addEventListener('input', cut);
  cut();
})();
</script>
)";

std::string row(const std::string& name, const std::string& value) {
  return fmt::format("<tr><th>{}</th><td class=\"num\">{}</td></tr>\n", markupEscape(name),
                     markupEscape(value));
}

std::string numbersTable(const GoldenCaseResult& r) {
  const ImageComparison& c = r.verdict.comparison;
  std::string t = "<table id=\"numbers\">\n";
  t += row("mode", goldenModeName(r.spec.mode));
  t += row("render", fmt::format("{} spp, seed {}, {} threads, {:.2f} s", r.render.spp,
                                 r.render.seed, r.render.threads, r.render.seconds));
  if (c.thresholds) {
    const CompareResult& k = *c.thresholds;
    t += row("mean error", fmt::format("{:.6g}", k.meanError));
    t += row("RMS error", fmt::format("{:.6g}", k.rmsError));
    t += row("PSNR", fmt::format("{:.2f} dB", k.psnr));
    t += row("max error", fmt::format("{:.6g} at ({}, {}) {}: {:.6g} vs {:.6g}", k.maxError, k.maxX,
                                      k.maxY, k.maxChannelName, k.maxReference, k.maxTest));
    t += row(
        "pixels over fail",
        fmt::format("{} of {} (fail {}, failrelative {}, failpercent {}%)", k.failedPixels,
                    k.totalPixels, r.spec.compare.thresholds.fail,
                    r.spec.compare.thresholds.failRelative, r.spec.compare.thresholds.failPercent));
    t += row("pixels over warn", fmt::format("{}", k.warnedPixels));
    t += row("NaN/Inf pixels", fmt::format("{}", k.nonFinitePixels));
  }
  if (c.flip)
    t += row("ꟻLIP", fmt::format("mean {:.5f}, median {:.5f}, max {:.5f}", c.flip->mean,
                                 c.flip->median, c.flip->max));
  if (c.statistical) t += row("statistical test", c.statistical->message);
  t += row("NaN/Inf samples", fmt::format("{}", r.render.invalidSamples));
  t += row("new warnings", fmt::format("{}", r.verdict.newWarnings.size()));
  t += "</table>\n";
  if (!r.verdict.regions.empty()) {
    t += fmt::format(
        "<h2>Material regions (tolerance {:.2f}%)</h2>\n<table id=\"regions\">\n<tr><th>material"
        "</th><th>pixels</th><th>reference mean RGB</th><th>test mean "
        "RGB</th><th>change</th></tr>\n",
        100 * r.spec.regionTolerance);
    for (const RegionCheck& g : r.verdict.regions)
      t += fmt::format(
          "<tr class=\"{}\"><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{:.5g} {:.5g} "
          "{:.5g}</td><td class=\"num\">{:.5g} {:.5g} {:.5g}</td><td "
          "class=\"num\">{:.3f}%</td></tr>\n",
          g.failed ? "fail" : "", markupEscape(g.material), g.pixels, g.reference[0],
          g.reference[1], g.reference[2], g.test[0], g.test[1], g.test[2], 100 * g.relativeChange);
    t += "</table>\n";
  }
  return t;
}

std::string figure(const std::string& id, const std::string& uri, const std::string& caption,
                   int width) {
  return fmt::format(
      "<figure><img id=\"{}\" class=\"pixelated\" src=\"{}\" width=\"{}\" alt=\"{}\"><figcaption>{}"
      "</figcaption></figure>\n",
      id, uri, width, markupEscape(caption), markupEscape(caption));
}

std::string writeText(const fs::path& path, const std::string& text) {
  return detail::writeAtomically(path, "report", [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    return out ? std::string() : fmt::format("cannot write {}", path.string());
  });
}

}  // namespace

std::vector<std::string> goldenPageNames(const GoldenSuiteResult& suite) {
  std::vector<std::string> names;
  std::set<std::string> taken{"index"};  // lower case, without ".html"
  for (const auto& c : suite.cases) {
    std::string n = c.spec.name;
    for (char& ch : n)
      if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.' && ch != '-' && ch != '_')
        ch = '_';
    auto folded = [](std::string s) {
      for (char& ch : s) ch = char(std::tolower(static_cast<unsigned char>(ch)));
      return s;
    };
    std::string unique = n;
    for (int k = 2; !taken.insert(folded(unique)).second; ++k) unique = fmt::format("{}-{}", n, k);
    names.push_back(unique + ".html");
  }
  return names;
}

std::string goldenCasePage(const GoldenCaseResult& r, std::string& html) {
  const std::string title = markupEscape(r.spec.name);
  html = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" + title +
         " - illum test</title>\n" + kStyle + "</head><body>\n";
  html += fmt::format(
      "<p><a href=\"index.html\">All cases</a></p>\n<h1>{} <span id=\"verdict\" class=\"verdict "
      "{}\">{}</span></h1>\n",
      title, verdictClass(r), markupEscape(goldenVerdictName(r)));
  std::vector<std::string> reasons = r.verdict.reasons;
  if (!r.error.empty()) reasons.insert(reasons.begin(), r.error);
  if (!reasons.empty()) {
    html += "<ul id=\"reasons\">\n";
    for (const std::string& reason : reasons) html += "<li>" + markupEscape(reason) + "</li>\n";
    html += "</ul>\n";
  }
  const ChannelImage& refImage = r.reference;
  const ChannelImage& testImage = r.render.image;
  const bool images = r.error.empty() && refImage.pixels() > 0 && testImage.pixels() > 0 &&
                      refImage.width == testImage.width && refImage.height == testImage.height;
  if (images) {
    std::string error;
    const ImageRGBA ref = rgbaFromChannelImage(refImage), test = rgbaFromChannelImage(testImage);
    double gain = 1;
    const std::string refUri = pngDataUri(ref, "", error);
    const std::string testUri = pngDataUri(test, "", error);
    const std::string diffUri = pngDataUri(differenceDisplay(ref, test, gain), "Raw", error);
    std::string flipUri;
    if (r.verdict.comparison.flip && !r.verdict.comparison.flip->errors.empty())
      flipUri = pngDataUri(flipErrorMap(*r.verdict.comparison.flip), "Raw", error);
    std::string statUri;
    const ImageComparison& c = r.verdict.comparison;
    if (c.statistical && c.statisticalReference && !c.statistical->failureMap.empty())
      statUri = pngDataUri(statisticalFailureImage(*c.statistical, *c.statisticalReference), "Raw",
                           error);
    if (!error.empty()) return error;
    // Small renders are shown enlarged, pixel for pixel.
    const int width = std::max(ref.width, std::min(256, ref.width * 4));
    html += "<h2>Side by side</h2>\n<div class=\"panels\">\n";
    html += figure("reference-image", refUri, "reference", width);
    html += figure("test-image", testUri, "test", width);
    html += figure(
        "difference-image", diffUri,
        fmt::format("|reference - test| x {:.3g} (the largest difference is white)", gain), width);
    if (!flipUri.empty()) html += figure("flip-map", flipUri, "ꟻLIP error map (magma)", width);
    if (!statUri.empty())
      html +=
          figure("statistical-map", statUri,
                 "statistical test: red pixels failed, orange ones lie in failing blocks", width);
    html += "</div>\n";
    html += fmt::format(
        "<h2>Flip</h2>\n<p><button id=\"flip-button\" type=\"button\">Show test</button> showing "
        "<b id=\"flip-label\">reference</b> (hover the image or press F to swap)</p>\n<div "
        "class=\"view\"><img id=\"flip-image\" class=\"pixelated\" width=\"{}\" src=\"{}\" "
        "data-reference=\"{}\" data-test=\"{}\" alt=\"flip view\"></div>\n",
        width * 2, refUri, refUri, testUri);
    html += fmt::format(
        "<h2>Slider</h2>\n<p>reference on the left, test on the right of the cut: <input "
        "id=\"slider-input\" type=\"range\" min=\"0\" max=\"100\" value=\"50\"></p>\n<div "
        "class=\"view\"><img id=\"slider-test\" class=\"pixelated\" width=\"{}\" src=\"{}\" "
        "alt=\"test\"><img id=\"slider-reference\" class=\"pixelated\" width=\"{}\" src=\"{}\" "
        "alt=\"reference\"></div>\n",
        width * 2, testUri, width * 2, refUri);
  }
  if (r.error.empty()) html += "<h2>Numbers</h2>\n" + numbersTable(r);
  if (!r.verdict.newWarnings.empty() || !r.render.warnings.empty()) {
    html += "<h2>Warnings of the render</h2>\n<ul>\n";
    for (const std::string& w : r.render.warnings) html += "<li>" + markupEscape(w) + "</li>\n";
    html += "</ul>\n";
  }
  html +=
      "<h2>Report</h2>\n<pre id=\"text-report\">" + markupEscape(goldenCaseText(r)) + "</pre>\n";
  if (images) html += kScript;
  html += "</body></html>\n";
  return {};
}

std::string goldenIndexPage(const GoldenSuiteResult& suite) {
  size_t failing = 0;
  for (const auto& c : suite.cases) failing += c.outcome() >= CompareOutcome::Fail;
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>illum "
      "test</title>\n" +
      std::string(kStyle) + "</head><body>\n";
  h += fmt::format("<h1>illum test: {} cases, {} failing</h1>\n", suite.cases.size(), failing);
  h += "<table id=\"cases\">\n<tr><th>case</th><th>mode</th><th>verdict</th><th>max error</th>"
       "<th>pixels over fail</th><th>largest region change</th><th>ꟻLIP mean</th><th>time</th>"
       "<th>first reason</th></tr>\n";
  const std::vector<std::string> pages = goldenPageNames(suite);
  for (size_t i = 0; i < suite.cases.size(); ++i) {
    const auto& c = suite.cases[i];
    const ImageComparison& cmp = c.verdict.comparison;
    std::string first = !c.error.empty()            ? c.error
                        : c.verdict.reasons.empty() ? std::string()
                                                    : c.verdict.reasons.front();
    h += fmt::format(
        "<tr><td><a href=\"{}\">{}</a></td><td>{}</td><td><span class=\"verdict {}\">{}</span></td>"
        "<td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td "
        "class=\"num\">{}</td><td class=\"num\">{:.2f} s</td><td>{}</td></tr>\n",
        markupEscape(pages[i]), markupEscape(c.spec.name), goldenModeName(c.spec.mode),
        verdictClass(c), markupEscape(goldenVerdictName(c)),
        cmp.thresholds ? fmt::format("{:.4g}", cmp.thresholds->maxError) : "-",
        cmp.thresholds ? fmt::format("{}", cmp.thresholds->failedPixels) : "-",
        c.verdict.regions.empty() ? "-" : fmt::format("{:.3f}%", 100 * c.verdict.worstRegionChange),
        cmp.flip ? fmt::format("{:.5f}", cmp.flip->mean) : "-", c.render.seconds,
        markupEscape(first));
  }
  h += "</table>\n</body></html>\n";
  return h;
}

std::string writeHtmlReport(const fs::path& dir, const GoldenSuiteResult& suite) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return fmt::format("cannot create {}: {}", dir.string(), ec.message());
  const std::vector<std::string> pages = goldenPageNames(suite);
  for (size_t i = 0; i < suite.cases.size(); ++i) {
    std::string html;
    if (std::string err = goldenCasePage(suite.cases[i], html); !err.empty()) return err;
    if (std::string err = writeText(dir / pages[i], html); !err.empty()) return err;
  }
  return writeText(dir / "index.html", goldenIndexPage(suite));
}

}  // namespace illum
