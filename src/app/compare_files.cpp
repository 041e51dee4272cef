#include "app/compare_files.h"

#include <fmt/format.h>
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <iterator>
#include <map>

#include "app/output_checks.h"
#include "film/exr_io.h"
#include "imaging/imaging.h"

namespace fs = std::filesystem;

namespace illum {
namespace {

bool isImageFile(const fs::path& p) {
  static const char* kExtensions[] = {".exr",  ".png", ".jpg", ".jpeg", ".tif",
                                      ".tiff", ".hdr", ".bmp", ".tga",  ".webp"};
  const std::string e = lowerExtension(p);
  return std::any_of(std::begin(kExtensions), std::end(kExtensions),
                     [&](const char* k) { return e == k; });
}

// Image files under `dir`, as relative generic paths, sorted.
std::vector<std::string> listImages(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
       it.increment(ec))
    if (it->is_regular_file(ec) && isImageFile(it->path()))
      out.push_back(fs::relative(it->path(), dir, ec).generic_string());
  std::sort(out.begin(), out.end());
  return out;
}

// Values already display-referred (maps): written as they are, through the view "Raw" for
// PNG/JPEG, or as a float EXR.
std::string writeDisplayImage(const fs::path& path, const ImageRGBA& image) {
  if (lowerExtension(path) == ".exr") return writeExr(path, image, ExrMetadata{});
  PreviewRequest request;
  request.view = "Raw";
  request.alpha = false;
  return writePreviewImage(path, image, request);
}

std::string writeDifference(const fs::path& path, const ChannelImage& diff,
                            const std::string& description) {
  if (diff.width <= 0 || diff.height <= 0) return "no difference image (images not comparable)";
  // A PNG or JPEG is a heat map (0 black, the largest difference at the top of magma); the EXR
  // holds the signed or absolute values themselves.
  if (lowerExtension(path) != ".exr") return writeDisplayImage(path, differenceHeatMap(diff));
  // The compared pixels keep their place in the image: a crop's difference is that crop, its
  // data window where the images' is (when that lies in a display window from 0, as illum's).
  const bool placed = diff.x0 >= 0 && diff.y0 >= 0;
  FilmImage film;
  film.region = placed ? PixelRegion{diff.x0, diff.y0, diff.x0 + diff.width, diff.y0 + diff.height}
                       : PixelRegion{0, 0, diff.width, diff.height};
  const int fullWidth = placed ? std::max(diff.displayWidth, film.region.x1) : diff.width;
  const int fullHeight = placed ? std::max(diff.displayHeight, film.region.y1) : diff.height;
  film.rgba = rgbaFromChannelImage(diff);
  for (int c = 0; c < diff.channels(); ++c) {
    const std::string& n = diff.names[size_t(c)];
    if (n != "R" && n != "G" && n != "B" && n != "A")
      film.planes.push_back({n, diff.planes[size_t(c)]});
  }
  ExrMetadata meta;
  meta.strings["illum/diffOf"] = description;
  return writeExr(path, film, fullWidth, fullHeight, meta);
}

// Where a per-case output goes: the path itself for one pair, else DIR/<case><extension>.
fs::path outputPath(const std::string& option, bool folderMode, const std::string& caseName,
                    const char* extension) {
  if (!folderMode) return option;
  fs::path p = fs::path(option) / caseName;
  p.replace_extension(extension);
  return p;
}

// A file `illum compare` reads or writes, and how a usage error names it.
struct PlannedFile {
  fs::path path;
  std::string flag, flagPath;  // an output: its flag and the flag's value (a folder per case)
  std::string description;     // an input: "the reference image itself", ...
};

// The images compareFiles() will read: the pair, or every image of the folders, and the second
// reference render(s).
std::vector<PlannedFile> plannedInputs(const CompareFilesRequest& req, bool refIsDir,
                                       bool testIsDir) {
  std::vector<PlannedFile> in;
  const auto add = [&](const fs::path& path, const char* description) {
    in.push_back({path, "", "", description});
  };
  const auto addFolder = [&](const std::string& dir, const char* description) {
    for (const auto& name : listImages(dir)) add(fs::path(dir) / name, description);
  };
  if (!refIsDir) {
    add(req.reference, "the reference image itself");
    add(testIsDir ? fs::path(req.test) / fs::path(req.reference).filename() : fs::path(req.test),
        "the test image itself");
  } else {
    addFolder(req.reference, "an image of the reference folder");
    if (testIsDir)
      addFolder(req.test, "an image of the test folder");
    else
      add(req.test, "the test image itself");
  }
  if (!req.secondReference.empty() && req.options.statistical) {
    if (refIsDir && fs::is_directory(req.secondReference))
      addFolder(req.secondReference, "an image of the --reference2 folder");
    else
      add(req.secondReference, "the --reference2 image itself");
  }
  return in;
}

// The files compareFiles() will write (one per compared pair and output flag) and the caller's
// `reports`.
std::vector<PlannedFile> plannedOutputs(const CompareFilesRequest& req, bool refIsDir,
                                        bool testIsDir, const std::vector<OutputFlag>& reports) {
  std::vector<std::string> pairs;  // the relative names both folders have
  if (refIsDir && testIsDir) {
    const std::vector<std::string> refs = listImages(req.reference), tests = listImages(req.test);
    std::set_intersection(refs.begin(), refs.end(), tests.begin(), tests.end(),
                          std::back_inserter(pairs));
  }
  std::vector<PlannedFile> out;
  const auto add = [&](const char* flag, const std::string& option, const char* extension) {
    if (option.empty()) return;
    if (!refIsDir) out.push_back({option, flag, option, ""});
    for (const auto& name : pairs)
      out.push_back({outputPath(option, true, name, extension), flag, option, ""});
  };
  add("--diff", req.diff, ".exr");
  add("--flip-map", req.flipMap, ".png");
  if (req.options.statistical) add("--stat-map", req.statisticalMap, ".png");
  for (const auto& r : reports)
    if (!r.path.empty() && r.path != "-") out.push_back({r.path, r.flag, r.path, ""});
  return out;
}

// "--diff a.exr", or in folder mode "--diff out would write out/a.exr, which".
std::string outputNamed(const PlannedFile& out) {
  if (out.path == out.flagPath) return fmt::format("{} {}", out.flag, out.flagPath);
  return fmt::format("{} {} would write {}, which", out.flag, out.flagPath, out.path.string());
}

std::string sameOutputTwice(const PlannedFile& first, const PlannedFile& second) {
  if (first.flag == second.flag)  // folder mode: a.exr and a.png both give out/a.exr
    return fmt::format(
        "{} {} would write {} twice: two compared images differ only in their "
        "extension",
        first.flag, first.flagPath, first.path.string());
  if (first.path == first.flagPath && second.path == second.flagPath)
    return fmt::format("{} {} and {} {} name the same file", first.flag, first.flagPath,
                       second.flag, second.flagPath);
  return fmt::format("{} {} and {} {} would both write {}", first.flag, first.flagPath, second.flag,
                     second.flagPath, second.path.string());
}

ImageComparison compareOne(const CompareFilesRequest& req, const std::string& name,
                           const fs::path& refPath, const fs::path& testPath, bool folderMode) {
  ChannelImage ref, test, second;
  const auto unreadable = [&](const std::string& err) {
    ImageComparison c = failedComparison(name, CompareOutcome::Unreadable, err);
    c.referencePath = refPath.string(), c.testPath = testPath.string();
    return c;
  };
  if (std::string err = loadComparisonImage(refPath, ref); !err.empty()) return unreadable(err);
  if (std::string err = loadComparisonImage(testPath, test); !err.empty()) return unreadable(err);
  const bool pair = !req.secondReference.empty() && req.options.statistical;
  fs::path secondPath;
  if (pair) {
    secondPath = folderMode && fs::is_directory(req.secondReference)
                     ? fs::path(req.secondReference) / name
                     : fs::path(req.secondReference);
    if (std::string err = loadComparisonImage(secondPath, second); !err.empty())
      return unreadable(err);
  }

  ImageComparison c = compareImageSet(ref, pair ? &second : nullptr, test, req.options);
  c.name = name;
  c.referencePath = refPath.string();
  c.testPath = testPath.string();
  if (pair) c.secondReferencePath = secondPath.string();
  if (c.outcome >= CompareOutcome::NotComparable && !c.thresholds) return c;

  // Each output is written to `path` by `write`; a failure names the flag and the file.
  const auto output = [&](const char* flag, const fs::path& path, const auto& write) {
    const std::string err = write(path);
    if (err.empty()) return;
    c.outcome = CompareOutcome::Unreadable;
    if (!c.error.empty()) c.error += "; ";
    c.error += outputError(flag, path, err);
  };
  if (!req.diff.empty() && c.thresholds && c.thresholds->outcome != CompareOutcome::NotComparable) {
    ChannelImage a = ref, b = test;
    if (!req.options.channels.empty()) {
      selectChannels(ref, req.options.channels, a);
      selectChannels(test, req.options.channels, b);
    }
    output("--diff", outputPath(req.diff, folderMode, name, ".exr"), [&](const fs::path& p) {
      return writeDifference(p, differenceImage(a, b, req.diffAbsolute, req.diffScale),
                             c.referencePath + " vs " + c.testPath);
    });
  }
  if (!req.flipMap.empty() && c.flip)
    output("--flip-map", outputPath(req.flipMap, folderMode, name, ".png"),
           [&](const fs::path& p) { return writeDisplayImage(p, flipErrorMap(*c.flip)); });
  if (!req.statisticalMap.empty() && c.statistical && c.statisticalReference &&
      c.statistical->outcome != CompareOutcome::NotComparable)
    output("--stat-map", outputPath(req.statisticalMap, folderMode, name, ".png"),
           [&](const fs::path& p) {
             return writeDisplayImage(
                 p, statisticalFailureImage(*c.statistical, *c.statisticalReference));
           });
  return c;
}

}  // namespace

std::string loadComparisonImage(const fs::path& path, ChannelImage& out) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return fmt::format("cannot read {}: no such file", path.string());
  if (lowerExtension(path) == ".exr") {
    ExrContents contents;
    if (readExrContents(path, contents).empty()) {
      out = channelImageFromExr(contents);
      return {};
    }
    // Not mappable to RGBA by OpenEXR alone (e.g. luminance only): the module reads it below.
  }
  ImageRGBA rgba;
  ImageFileInfo info;
  if (std::string err = readImage(path, rgba, &info); !err.empty()) return err;
  out = channelImageFromRgba(rgba, info.channels == 2 || info.channels >= 4);
  out.displayReferred = !info.floatPixels;
  return {};
}

std::string outputError(const std::string& flag, const fs::path& path, const std::string& error) {
  // The writers say "cannot write <kind> <path>: <why>"; the why is what is kept.
  const std::string named = path.string() + ": ";
  const size_t at = error.find(named);
  const std::string why = at == std::string::npos ? error : error.substr(at + named.size());
  return fmt::format("cannot write {} {}: {}", flag, path.string(), why);
}

std::string outputOverwrites(const CompareFilesRequest& req,
                             const std::vector<OutputFlag>& reports) {
  std::error_code ec;
  const bool refIsDir = fs::is_directory(req.reference, ec);
  const bool testIsDir = fs::is_directory(req.test, ec);
  std::map<std::string, const PlannedFile*> files;
  const std::vector<PlannedFile> inputs = plannedInputs(req, refIsDir, testIsDir);
  for (const PlannedFile& in : inputs) files.emplace(fileIdentity(in.path), &in);
  const std::vector<PlannedFile> outputs = plannedOutputs(req, refIsDir, testIsDir, reports);
  for (const PlannedFile& out : outputs) {
    const auto [it, isNew] = files.emplace(fileIdentity(out.path), &out);
    if (isNew) continue;
    const PlannedFile& earlier = *it->second;
    if (earlier.flag.empty()) return outputNamed(out) + " is " + earlier.description;
    return sameOutputTwice(earlier, out);
  }
  return {};
}

std::vector<ImageComparison> compareFiles(const CompareFilesRequest& req) {
  std::error_code ec;
  const bool refIsDir = fs::is_directory(req.reference, ec);
  const bool testIsDir = fs::is_directory(req.test, ec);
  if (!refIsDir) {
    // idiff: a folder as the second argument means the same file name inside it.
    fs::path test =
        testIsDir ? fs::path(req.test) / fs::path(req.reference).filename() : fs::path(req.test);
    return {compareOne(req, test.string(), req.reference, test, false)};
  }
  if (!testIsDir) {
    ImageComparison c = failedComparison(req.test, CompareOutcome::NotComparable,
                                         "the reference is a folder, the test is not");
    c.referencePath = req.reference, c.testPath = req.test;
    return {c};
  }
  std::vector<ImageComparison> cases;
  const std::vector<std::string> refs = listImages(req.reference), tests = listImages(req.test);
  for (const auto& name : refs) {
    const fs::path t = fs::path(req.test) / name;
    if (!std::binary_search(tests.begin(), tests.end(), name)) {
      ImageComparison c =
          failedComparison(name, CompareOutcome::Unreadable, "missing in the test folder");
      c.referencePath = (fs::path(req.reference) / name).string(), c.testPath = t.string();
      cases.push_back(c);
      continue;
    }
    cases.push_back(compareOne(req, name, fs::path(req.reference) / name, t, true));
  }
  for (const auto& name : tests)
    if (!std::binary_search(refs.begin(), refs.end(), name)) {
      ImageComparison c =
          failedComparison(name, CompareOutcome::Unreadable, "no reference for this test image");
      c.referencePath = (fs::path(req.reference) / name).string();
      c.testPath = (fs::path(req.test) / name).string();
      cases.push_back(c);
    }
  if (cases.empty()) {
    ImageComparison c =
        failedComparison(req.reference, CompareOutcome::Unreadable, "no images in the folders");
    c.referencePath = req.reference, c.testPath = req.test;
    cases.push_back(c);
  }
  return cases;
}

}  // namespace illum
