// `illum compare REF TEST [options]`: the flags, and the thin layer from them to
// app/compare_files.h (loading, pairing, output images) and film/comparison_report.h (text,
// JSON, JUnit). Exit codes follow idiff: 0 pass, 1 warn, 2 fail, 3 not comparable, 4 unreadable
// (the worst over all compared files).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>

#include "app/commands.h"
#include "app/number_checks.h"
#include "film/atomic_file.h"
#include "film/comparison_report.h"

namespace illum {
namespace {

const char* kCompareFooter = R"(Modes (combined into one verdict, the worst of them):
  thresholds   idiff's: a pixel fails when a channel differs by more than --fail (and, if
               set, by more than --failrelative of the mean of the two values); the result
               FAILS when more than --failpercent % of the pixels fail or any difference
               exceeds --hardfail, unless --allowfailures N > 0 and no more than N pixels
               fail; else WARNS likewise with --warn, --warnrelative, --warnpercent,
               --hardwarn. NaN, +Inf or -Inf in either image always fails, in every
               mode, even where both images hold the same value (nonfinite_pixels counts
               them; the statistical test's variance layers and --reference2 too).
  --flip       LDR-FLIP for PNG/JPEG (sRGB), HDR-FLIP for EXR (Andersson et al. 2020, 2021);
               prints mean, median, max; --flip-fail T fails when the mean exceeds T.
  --statistical
               Welch's test of every pixel and of block means at 2, 4, 8, ... pixels against
               the reference's variance layer (illum render --aov variance) or, with
               --reference2, the mean and variance of two reference renders; alpha is the
               family-wise significance, Sidak-corrected over all tests. Thresholds count
               only when one is given explicitly.
Every channel of every layer is compared (--channels narrows it); alpha too, so an image with
A against one without (an RGBA EXR against an RGB PNG or EXR) is not comparable: --channels
R,G,B compares the colour alone. An EXR's pixels lie where its data window puts them (a
--crop or --tile render): every coordinate reported is the image's, and two images whose data
windows differ (origin or size) are not comparable. Two folders compare file by file by
relative name; a folder as TEST alone means TEST/<name of REF>.
An output (--diff, --flip-map, --stat-map, --json, --junit) that would replace an input image,
or a file another output writes, is a usage error (exit 1) and nothing is written.
Exit codes: 0 pass, 1 warn, 2 fail, 3 not comparable (size, data window or channels), 4
unreadable input or output not written.)";

std::string writeTextFile(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::cout << text;
    return {};
  }
  return detail::writeAtomically(path, "report", [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    return out ? std::string() : std::string(std::strerror(errno));
  });
}

// A case's error for stderr. Of two folders, the error is led by the case's name unless it
// names one of the case's files already: "cannot read ref/a.exr: ..." needs no "a.exr: ".
// Two files on the command line are the only case and need no name.
std::string caseError(const ImageComparison& c, bool folders) {
  if (!folders) return c.error;
  for (const std::string& named : {c.name, c.referencePath, c.testPath})
    if (!named.empty() && c.error.find(named) != std::string::npos) return c.error;
  return c.name + ": " + c.error;
}

}  // namespace

CLI::App* addCompareCommand(CLI::App& app, CompareOptions& o, CompareCliState& state) {
  CompareFilesRequest& r = o.request;
  CompareThresholds& t = r.options.thresholds;
  auto* c = app.add_subcommand(
      "compare", "Compare images or folders of images (idiff's thresholds, FLIP, statistical)");
  state.command = c;
  c->add_option("reference", r.reference, "Reference image, or folder of images")->required();
  c->add_option("test", r.test, "Image to test, or folder (same relative names)")->required();

  const char* g = "Thresholds (idiff)";
  c->add_option("--fail", t.fail, "Per-channel absolute difference that fails a pixel (1e-6)")
      ->group(g)
      ->check(numberIn(compareBounds("fail")));
  c->add_option("--failrelative", t.failRelative,
                "Also needed to fail: difference over the mean of the two values (0: off)")
      ->group(g)
      ->check(numberIn(compareBounds("failrelative")));
  c->add_option("--failpercent", t.failPercent, "Percentage of pixels allowed to fail (0)")
      ->group(g)
      ->check(numberIn(compareBounds("failpercent")));
  c->add_option("--hardfail", t.hardFail, "Any difference over this fails (inf)")
      ->group(g)
      ->check(numberIn(compareBounds("hardfail")));
  c->add_option("--allowfailures", t.allowFailures,
                "Pass outright when no more than N pixels fail, by any amount (0: off)")
      ->group(g);
  c->add_option("--warn", t.warn, "Per-channel absolute difference that warns (1e-6)")
      ->group(g)
      ->check(numberIn(compareBounds("warn")));
  c->add_option("--warnrelative", t.warnRelative,
                "Also needed to warn: difference over the mean of the two values (0: off)")
      ->group(g)
      ->check(numberIn(compareBounds("warnrelative")));
  c->add_option("--warnpercent", t.warnPercent, "Percentage of pixels allowed to warn (0)")
      ->group(g)
      ->check(numberIn(compareBounds("warnpercent")));
  c->add_option("--hardwarn", t.hardWarn, "Any difference over this warns (inf)")
      ->group(g)
      ->check(numberIn(compareBounds("hardwarn")));
  c->add_option("--channels", state.channels,
                "Compare only these channels, e.g. R,G,B or albedo.R,albedo.G (default: all)")
      ->group(g);

  g = "Difference image";
  c->add_option("--diff", r.diff,
                "Write reference - test: an EXR holds every compared channel; a PNG or JPEG is a "
                "heat map of the largest channel difference (black 0, brightest the image's "
                "largest)")
      ->group(g);
  c->add_flag("--abs", r.diffAbsolute, "--diff holds |reference - test|")->group(g);
  c->add_option("--scale", r.diffScale, "Multiply the --diff image by this factor (1)")
      ->group(g)
      ->check(finiteNumber());

  g = "FLIP";
  FlipOptions& f = r.options.flipOptions;
  c->add_flag("--flip", r.options.flip, "Compute FLIP of R, G, B (LDR for PNG/JPEG, HDR for EXR)")
      ->group(g);
  c->add_option("--flip-fail", r.options.flipFail,
                "Fail when the mean FLIP exceeds T (implies --flip)")
      ->type_name("T")
      ->group(g)
      ->check(numberIn(compareBounds("flip_fail")));
  c->add_option("--flip-map", r.flipMap,
                "Write the FLIP error map in the magma colour map (PNG; implies --flip)")
      ->group(g);
  c->add_option("--flip-ppd", f.pixelsPerDegree,
                "Pixels per degree of the viewer (67.02: 0.7 m wide 4K screen at 0.7 m)")
      ->group(g)
      ->check(finitePositive());
  c->add_option("--flip-tonemapper", state.toneMapper,
                "HDR-FLIP tone mapper: aces, hable, reinhard")
      ->check(CLI::IsMember({"aces", "hable", "reinhard"}))
      ->group(g);
  c->add_option("--flip-exposure", state.flipExposure,
                "HDR-FLIP start and stop exposure in stops (default: from the reference)")
      ->expected(2)
      ->type_name("START STOP")
      ->group(g)
      ->check(finiteNumber());
  c->add_option("--flip-exposures", f.exposures,
                "Number of HDR-FLIP exposures (default: one per stop, at least 2)")
      ->check(CLI::Range(1, 1000))
      ->group(g);

  g = "Statistical";
  StatisticalOptions& s = r.options.statisticalOptions;
  c->add_flag("--statistical", r.options.statistical,
              "Test the difference against Monte Carlo noise (needs the reference's variance "
              "layer, or --reference2)")
      ->group(g);
  c->add_option("--reference2", r.secondReference,
                "A second reference render (same spp, other seed): REF and it give the mean, "
                "their difference the variance")
      ->group(g);
  c->add_option("--alpha", s.alpha, "Family-wise significance of the statistical test (0.01)")
      ->check(numberIn(compareBounds("alpha")))
      ->group(g);
  c->add_option("--allowed-fraction", s.allowedFailFraction,
                "Fraction of pixels (and of the blocks of each size) that may fail (0.0025)")
      ->check(numberIn(compareBounds("allowed_fraction")))
      ->group(g);
  c->add_option(
       "--stat-map", r.statisticalMap,
       "Write the failing pixels (red) and blocks (orange) over the dimmed reference (PNG)")
      ->group(g);

  g = "Output";
  c->add_option("--json", o.json, "Write every number as JSON to FILE (- for standard output)")
      ->group(g);
  c->add_option("--junit", o.junit, "Write JUnit XML to FILE: one testcase per compared file")
      ->group(g);
  c->add_flag("-q,--quiet", o.quiet, "Only the exit code (and --json/--junit)")->group(g);
  c->footer(kCompareFooter);
  return c;
}

std::string finishCompareOptions(CompareOptions& o, CompareCliState& state) {
  ComparisonOptions& opt = o.request.options;
  opt.channels = splitChannelList(state.channels);
  if (!state.channels.empty() && opt.channels.empty()) return "--channels names no channel";
  if (!parseToneMapper(state.toneMapper, opt.flipOptions.toneMapper))
    return "unknown --flip-tonemapper " + state.toneMapper;
  if (state.flipExposure.size() == 2) {
    opt.flipOptions.startExposure = state.flipExposure[0];
    opt.flipOptions.stopExposure = state.flipExposure[1];
  }
  if (!(opt.flipOptions.pixelsPerDegree > 0)) return "--flip-ppd must be positive";
  if (!std::isnan(opt.flipFail) || !o.request.flipMap.empty()) opt.flip = true;
  if (!o.request.secondReference.empty() && !opt.statistical)
    return "--reference2 is for --statistical";
  if (!o.request.statisticalMap.empty() && !opt.statistical)
    return "--stat-map is for --statistical";
  bool thresholdGiven = false;
  for (const char* name :
       {"--fail", "--failrelative", "--failpercent", "--hardfail", "--allowfailures", "--warn",
        "--warnrelative", "--warnpercent", "--hardwarn"})
    thresholdGiven = thresholdGiven || state.command->count(name) > 0;
  opt.thresholdsCount = !opt.statistical || thresholdGiven;
  return outputOverwrites(o.request, {{"--json", o.json}, {"--junit", o.junit}});
}

int runCompare(const CompareOptions& o) {
  const std::vector<ImageComparison> cases = compareFiles(o.request);
  const ComparisonOptions& opt = o.request.options;
  // With --json -, the report goes to stderr so that stdout is the JSON alone.
  std::ostream& report = o.json == "-" ? std::cerr : std::cout;
  // Each error once, on stderr; the report keeps the verdict (and --json its "error").
  std::error_code ec;
  const bool folders = std::filesystem::is_directory(o.request.reference, ec);
  for (const auto& c : cases) {
    if (!o.quiet) report << comparisonText(c, opt, /*withError=*/false);
    if (!c.error.empty()) std::cerr << "illum compare: error: " << caseError(c, folders) << '\n';
  }
  const CompareOutcome overall = overallOutcome(cases);
  if (!o.quiet && cases.size() > 1) {
    size_t counts[5] = {};
    for (const auto& c : cases) ++counts[int(c.outcome)];
    report << fmt::format(
        "{} files: {} passed, {} warned, {} failed, {} not comparable, {} unreadable: {}\n",
        cases.size(), counts[0], counts[1], counts[2], counts[3], counts[4], outcomeName(overall));
  }
  int code = int(overall);
  const auto write = [&](const char* flag, const std::string& path, const std::string& text) {
    if (path.empty()) return;
    if (std::string err = writeTextFile(path, text); !err.empty()) {
      std::cerr << "illum compare: error: " << outputError(flag, path, err) << '\n';
      code = int(CompareOutcome::Unreadable);
    }
  };
  write("--json", o.json, comparisonJson(cases, opt));
  write("--junit", o.junit, comparisonJunit(cases, opt, "illum compare"));
  return code;
}

}  // namespace illum
