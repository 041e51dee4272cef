#include <fmt/format.h>

#include <iostream>

#include "app/commands.h"
#include "film/exr_io.h"
#include "imaging/imaging.h"

namespace illum {

// Exit codes follow idiff: 0 pass, 1 warn, 2 fail, 3 not comparable, 4 unreadable.
// EXRs are read with OpenEXR; other formats (PNG, JPEG, ...) through the imaging module, as
// stored (no colour conversion).
int runCompare(const CompareOptions& opt) {
  ImageRGBA ref, test;
  if (std::string err = readImage(opt.reference, ref); !err.empty()) {
    std::cerr << "illum compare: error: " << err << '\n';
    return 4;
  }
  if (std::string err = readImage(opt.test, test); !err.empty()) {
    std::cerr << "illum compare: error: " << err << '\n';
    return 4;
  }
  CompareResult r = compareImages(ref, test, opt.thresholds);
  if (!opt.quiet) {
    std::cout << fmt::format("Comparing \"{}\" and \"{}\"\n", opt.reference, opt.test);
    if (r.outcome == CompareOutcome::NotComparable) {
      std::cout << r.message << '\n';
    } else {
      std::cout << fmt::format("  Mean error = {:.6g}\n  RMS error = {:.6g}\n  Peak SNR = {:.6g}\n",
                               r.meanError, r.rmsError, r.psnr);
      std::cout << fmt::format("  Max error  = {:.6g} @ ({}, {}, {})\n", r.maxError, r.maxX, r.maxY,
                               "RGBA"[r.maxChannel & 3]);
      std::cout << fmt::format(
          "  {} pixels ({:.3g}%) over {}\n", r.failedPixels,
          r.totalPixels ? 100.0 * double(r.failedPixels) / double(r.totalPixels) : 0.0,
          opt.thresholds.fail);
      std::cout << fmt::format(
          "  {} pixels ({:.3g}%) over {}\n", r.warnedPixels,
          r.totalPixels ? 100.0 * double(r.warnedPixels) / double(r.totalPixels) : 0.0,
          opt.thresholds.warn);
      const char* verdict = r.outcome == CompareOutcome::Pass   ? "PASS"
                            : r.outcome == CompareOutcome::Warn ? "WARNING"
                                                                : "FAILURE";
      std::cout << verdict << '\n';
    }
  }
  if (!opt.diff.empty() && r.outcome != CompareOutcome::NotComparable) {
    ExrMetadata meta;
    meta.strings["illum/diffOf"] = opt.reference + " vs " + opt.test;
    if (std::string err = writeExr(opt.diff, differenceImage(ref, test), meta); !err.empty()) {
      std::cerr << "illum compare: error: " << err << '\n';
      return 4;
    }
  }
  return int(r.outcome);
}

}  // namespace illum
