// `illum test DIR [options]`: the golden-image suite of a folder (app/golden_suite.h), a line
// per case as it finishes, the summary table, JUnit XML and the HTML report.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>

#include "app/cli.h"
#include "app/commands.h"
#include "app/golden_report.h"
#include "app/golden_suite.h"
#include "app/html_report.h"
#include "app/output_checks.h"
#include "core/diagnostics.h"
#include "film/atomic_file.h"

namespace illum {
namespace {

const char* kTestFooter =
    R"(Layout: one folder per case, DIR/NAME/ with NAME.toml (and what it reads), the reference
NAME.exr and the note NAME.json (mode, tolerances, how the reference was made); or, with
--references REFS, REFS/NAME/NAME.{exr,json} whose "scene" is relative to DIR (default
NAME/NAME.toml). Modes: threshold (seed and spp pinned: per-pixel relative thresholds and
per-material region means), statistical (the reference rendered at other settings, tested
against its variance layer), flip (FLIP mean). A case also fails on any NaN/Inf sample and on
any warning its note does not list.
Exit codes: 0 every case passed (warnings included), 1 usage error, 2 a case failed or could
not run (a folder without its note, a missing reference or scene), 4 --junit or --report not
written.)";

std::string writeFile(const std::string& path, const char* flag, const std::string& text) {
  return detail::writeAtomically(path, flag, [&](const std::filesystem::path& tmp) {
    errno = 0;
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    return out ? std::string() : std::string(errno ? std::strerror(errno) : "write failed");
  });
}

}  // namespace

CLI::App* addTestCommand(CLI::App& app, TestOptions& o) {
  auto* t = app.add_subcommand(
      "test", "Render a folder of golden cases and compare each with its reference");
  t->add_option("dir", o.scenes, "Folder of cases (NAME/NAME.toml, .exr, .json), or of scenes")
      ->required();
  t->add_option("--references", o.references,
                "Folder of references REFS/NAME/NAME.{exr,json} for the scenes in DIR");
  t->add_option("--filter", o.filter, "Run only the cases whose name matches REGEX")
      ->type_name("REGEX");
  t->add_flag("--update", o.update,
              "Render the references instead (creating NAME.json with default tolerances where "
              "missing; records the command, version, seed and spp)");
  t->add_option("--jobs", o.jobs, "Cases rendered side by side, each with its share of threads")
      ->check(CLI::Range(1, 256));
  t->add_option("--threads", o.threads, "Threads shared by all jobs (default: every core)")
      ->check(CLI::Range(0, 4096));
  t->add_option("--junit", o.junit, "Write JUnit XML, one testcase per case")->type_name("FILE");
  t->add_option("--report", o.report,
                "Write DIR/index.html and a self-contained page per case (images, flip and "
                "slider views, numbers, verdict)")
      ->type_name("DIR");
  t->add_flag("-q,--quiet", o.quiet, "No line per case (the summary is still printed)");
  t->footer(kTestFooter);
  return t;
}

int runTest(const TestOptions& o) {
  // The folders named must exist, and the reports be writable, before any case runs.
  std::error_code ec;
  for (const std::string& dir : {o.scenes, o.references})
    if (!dir.empty() && !std::filesystem::is_directory(dir, ec)) {
      std::cerr << fmt::format("illum test: error: {} is not a folder{}\n", dir,
                               std::filesystem::exists(dir, ec) ? "" : " (no such folder)");
      return kExitUsage;
    }
  for (const auto& [flag, file] :
       {std::pair<const char*, std::string>{"--junit", o.junit},
        {"--report", o.report.empty() ? std::string() : o.report + "/index.html"}})
    if (!file.empty())
      if (std::string problem = outputNotWritable(file); !problem.empty()) {
        std::cerr << "illum test: error: " << flag << ": " << problem << '\n';
        return kExitWrite;
      }
  GoldenSuiteOptions options;
  options.layout.scenes = o.scenes;
  options.layout.references = o.references;
  {
    // The reports never replace a case's own files (--junit over a reference wrote XML into
    // it, and the next run said "not an OpenEXR file").
    std::vector<NamedInput> inputs;
    for (const GoldenCase& c : discoverGoldenCases(options.layout, o.update))
      for (const auto& [file, what] : {std::pair{c.reference, "reference"},
                                       std::pair{c.note, "note"}, std::pair{c.scene, "scene"}})
        if (!file.empty()) inputs.push_back({file, fmt::format("case {}'s {}", c.name, what)});
    std::vector<std::pair<std::string, std::filesystem::path>> outputs;
    if (!o.junit.empty()) outputs.emplace_back("--junit", o.junit);
    if (!o.report.empty())
      outputs.emplace_back("--report", std::filesystem::path(o.report) / "index.html");
    if (std::string problem = outputOverInput(outputs, inputs); !problem.empty()) {
      std::cerr << "illum test: error: " << printable(problem) << '\n';
      return kExitUsage;
    }
  }
  options.filter = o.filter;
  options.update = o.update;
  options.jobs = o.jobs;
  options.threads = o.threads;
  options.keepImages = !o.report.empty();
  if (!o.quiet)
    options.onCase = [](const GoldenCaseResult& r, size_t done, size_t total) {
      std::cerr << goldenCaseLine(r, done, total) << '\n';
    };
  const GoldenSuiteResult suite = runGoldenSuite(options);
  if (!suite.error.empty()) {
    std::cerr << "illum test: error: " << suite.error << '\n';
    return kExitUsage;
  }
  if (suite.cases.empty()) {
    std::cerr << fmt::format("illum test: error: no cases in {}{}{}\n", o.scenes,
                             o.filter.empty() ? "" : " match --filter ", o.filter);
    return kExitLoad;
  }
  std::cout << goldenSummaryTable(suite);
  int rc = suite.passed() ? kExitOk : kExitLoad;
  if (!o.junit.empty())
    if (std::string err = writeFile(o.junit, "--junit", goldenJunit(suite)); !err.empty()) {
      std::cerr << "illum test: error: " << err << '\n';
      rc = kExitWrite;
    }
  if (!o.report.empty()) {
    if (std::string err = writeHtmlReport(o.report, suite); !err.empty()) {
      std::cerr << "illum test: error: " << err << '\n';
      rc = kExitWrite;
    } else if (!o.quiet) {
      std::cerr << fmt::format("report: {}/index.html\n", o.report);
    }
  }
  return rc;
}

}  // namespace illum
