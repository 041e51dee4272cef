// `illum merge`: parts of one render (regions from --crop/--tile, sample ranges from --samples)
// added up from their checkpoints' exact sums, so the merged image is the same bits as the
// single render (core/exact_sum.h).
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <iostream>
#include <sstream>

#include "app/cli.h"
#include "app/commands.h"
#include "app/host_name.h"
#include "app/output_checks.h"
#include "app/render_parts.h"
#include "film/checkpoint.h"
#include "film/exr_io.h"

namespace fs = std::filesystem;

namespace illum {

namespace {

struct Part {
  fs::path exr, checkpoint;
  Film film;
  CheckpointFields fields;
  uint32_t begin = 0, end = 0;  // samples [begin, end) of every pixel of the region
  uint32_t requested = 0;       // the end its render asked for (end is less when a limit hit)
};

bool parseNumbers(const std::string& text, std::vector<long long>& out, size_t count) {
  std::istringstream in(text);
  out.clear();
  for (long long v; in >> v;) out.push_back(v);
  return out.size() == count;
}

std::string describe(const PixelRegion& r) {
  return fmt::format("[{}, {}) x [{}, {})", r.x0, r.x1, r.y0, r.y1);
}

}  // namespace

int runMerge(const MergeOptions& opt) {
  auto refuse = [&](const std::string& why) {
    std::cerr << "illum merge: error: " << why << '\n';
    return kExitLoad;
  };
  // The output is checked before any part is read: merge writes an EXR, and never over a part.
  const fs::path output(opt.output);
  if (lowerExtension(output) != ".exr") {
    std::cerr << "illum merge: error: -o " << opt.output
              << ": merge writes an EXR (.exr); convert it afterwards for other formats\n";
    return kExitUsage;
  }
  for (const std::string& name : opt.parts) {
    const fs::path given(name);
    const bool isCheckpoint = given.extension() == ".checkpoint";
    const fs::path exr = isCheckpoint ? fs::path(given).replace_extension() : given;
    if (samePath(output, exr) || samePath(output, checkpointPath(exr))) {
      std::cerr << "illum merge: error: -o " << opt.output << " is part " << name
                << " itself: the merge would replace it; choose another name\n";
      return kExitUsage;
    }
  }
  if (std::string problem = outputNotWritable(output); !problem.empty()) {
    std::cerr << "illum merge: error: " << problem << '\n';
    return kExitWrite;
  }
  std::vector<Part> parts;
  for (const std::string& name : opt.parts) {
    Part p;
    const fs::path given(name);
    if (given.extension() == ".checkpoint") {
      p.checkpoint = given;
      p.exr = fs::path(given).replace_extension();
    } else {
      p.exr = given;
      p.checkpoint = checkpointPath(given);
    }
    if (std::string err = readCheckpoint(p.checkpoint, p.film, p.fields); !err.empty())
      return refuse(
          fmt::format("part {}: {} (parts are rendered with --tile, --crop or "
                      "--samples, which leave a checkpoint beside the EXR)",
                      name, err));
    if (p.fields["complete"] != "true")
      return refuse(fmt::format(
          "part {} is incomplete ({} of its spp done): finish it with the same command and "
          "--resume",
          name, p.film.minCount()));
    std::vector<long long> samples;
    long long reached = 0;
    const std::string& r = p.fields["reached"];
    if (!parseNumbers(p.fields["samples"], samples, 2) || samples[1] <= samples[0] ||
        std::from_chars(r.data(), r.data() + r.size(), reached).ec != std::errc() ||
        reached <= samples[0])
      return refuse(fmt::format("part {}: its checkpoint has no usable sample range", name));
    p.begin = uint32_t(samples[0]);
    p.end = uint32_t(reached);
    p.requested = uint32_t(std::max(samples[1], reached));
    parts.push_back(std::move(p));
  }

  // One render: everything but the part must match the first part.
  const Part& first = parts.front();
  for (size_t i = 1; i < parts.size(); ++i) {
    if (std::string why =
            identityMismatch(parts[i].fields, first.fields, false, "the first part's");
        !why.empty())
      return refuse(fmt::format("part {} is not from the same render as the first part, {}: {}",
                                parts[i].exr.string(), first.exr.string(), why));
    if (!(parts[i].film.channels() == first.film.channels()))
      return refuse(fmt::format("parts {} and {} hold different channels", parts[i].exr.string(),
                                first.exr.string()));
  }
  int width = 0, height = 0;
  if (std::sscanf(first.fields.at("resolution").c_str(), "%dx%d", &width, &height) != 2 ||
      width <= 0 || height <= 0)
    return refuse(fmt::format("part {}: unusable resolution", first.exr.string()));

  // No sample of a pixel twice, and every pixel with the same samples [0, N).
  for (size_t i = 0; i < parts.size(); ++i)
    for (size_t j = i + 1; j < parts.size(); ++j) {
      const PixelRegion &a = parts[i].film.region(), &b = parts[j].film.region();
      const PixelRegion both{std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::min(a.x1, b.x1),
                             std::min(a.y1, b.y1)};
      const uint32_t lo = std::max(parts[i].begin, parts[j].begin);
      const uint32_t hi = std::min(parts[i].end, parts[j].end);
      if (!both.empty() && lo < hi)
        return refuse(
            fmt::format("parts {} and {} overlap: both hold samples [{}, {}) of pixels "
                        "{}",
                        parts[i].exr.string(), parts[j].exr.string(), lo, hi, describe(both)));
    }
  uint32_t total = 0;
  for (const Part& p : parts) total = std::max(total, p.end);
  std::vector<uint32_t> coverage(size_t(width) * size_t(height), 0);
  for (const Part& p : parts) {
    const PixelRegion& r = p.film.region();
    if (r.x1 > width || r.y1 > height)
      return refuse(fmt::format("part {}: region {} lies outside the {}x{} image", p.exr.string(),
                                describe(r), width, height));
    for (int y = r.y0; y < r.y1; ++y)
      for (int x = r.x0; x < r.x1; ++x)
        coverage[size_t(y) * size_t(width) + size_t(x)] += p.end - p.begin;
  }
  size_t short_ = 0;
  PixelRegion missing{width, height, 0, 0};
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      if (coverage[size_t(y) * size_t(width) + size_t(x)] != total) {
        ++short_;
        missing = {std::min(missing.x0, x), std::min(missing.y0, y), std::max(missing.x1, x + 1),
                   std::max(missing.y1, y + 1)};
      }
  if (short_) {
    // A part that ends before the others where pixels are short: name it, and the one that
    // goes further, rather than suggest that something is missing.
    const Part* longest = &parts.front();
    for (const Part& p : parts)
      if (p.end > longest->end) longest = &p;
    for (const Part& p : parts) {
      if (p.end >= total) continue;
      const PixelRegion& r = p.film.region();
      bool pShort = false;
      for (int y = r.y0; y < r.y1 && !pShort; ++y)
        for (int x = r.x0; x < r.x1 && !pShort; ++x)
          pShort = coverage[size_t(y) * size_t(width) + size_t(x)] != total;
      if (!pShort) continue;
      if (p.end < p.requested)
        return refuse(fmt::format(
            "part {}: stopped at sample {} of the {} it asked for (a --time-limit?), while part "
            "{} goes to {}: finish it with the same command, --resume and no limit",
            p.exr.string(), p.end, p.requested, longest->exr.string(), total));
      return refuse(fmt::format(
          "part {}: holds samples [{}, {}) of pixels {}, but part {} goes to sample {} and no "
          "part holds the rest there (parts of one render need the same spp, or --samples "
          "ranges that add up to it)",
          p.exr.string(), p.begin, p.end, describe(r), longest->exr.string(), total));
    }
    return refuse(fmt::format(
        "the parts do not cover the image: {} pixel(s) within {} lack some of samples [0, {}) "
        "(missing tiles or sample ranges?)",
        short_, describe(missing), total));
  }

  Film merged(PixelRegion{0, 0, width, height}, first.film.channels(), 0);
  for (const Part& p : parts) merged.merge(p.film);

  uint32_t aovMask = 0;
  const std::string aovs = first.fields.at("aovs");
  if (aovs != "none") parseAovList(aovs, aovMask);
  // The metadata of the first part's EXR, updated to describe the whole.
  ExrMetadata meta;
  std::map<std::string, std::string> partMeta;
  double seconds = 0;
  std::string names, table;
  for (const Part& p : parts) {
    std::map<std::string, std::string> m;
    if (readExrMetadata(p.exr, m).empty()) {
      if (partMeta.empty()) partMeta = m;
      if (auto it = m.find("illum/renderSeconds"); it != m.end())
        seconds += std::atof(it->second.c_str());
    }
    names += (names.empty() ? "" : " ") + p.exr.string();
    // One line per part: where it ran and under which job (README, Rendering on a cluster).
    auto field = [&](const char* key) {
      auto it = m.find(key);
      return it == m.end() || it->second.empty() ? std::string("-") : it->second;
    };
    const PixelRegion& r = p.film.region();
    table += fmt::format("{}{} region={},{},{},{} samples={}:{} host={} job={} seconds={}",
                         table.empty() ? "" : "\n", p.exr.filename().string(), r.x0, r.y0, r.x1,
                         r.y1, p.begin, p.end, field("illum/host"), field("illum/jobId"),
                         field("illum/renderSeconds"));
  }
  for (const auto& [k, v] : partMeta)
    if (k.rfind("illum/", 0) == 0 || k == "software") meta.strings[k] = v;
  // What describes the whole render is also in the checkpoints (a merge of `.checkpoint` files
  // whose EXRs are gone): the first part's, as its EXR would say.
  const std::string prefix = kMetaPrefix;
  for (const auto& [k, v] : first.fields)
    if (k.rfind(prefix, 0) == 0) meta.strings[k.substr(prefix.size())] = v;
  meta.strings["capDate"] = capDateNow();
  meta.strings["illum/commandLine"] = opt.commandLine;
  meta.strings["illum/mergedFrom"] = names;
  meta.strings["illum/parts"] = table;
  meta.strings["illum/host"] = hostName();
  meta.strings.erase("illum/jobId");
  if (!opt.jobId.empty()) meta.strings["illum/jobId"] = opt.jobId;
  meta.strings["illum/complete"] = "true";
  meta.strings["illum/spp"] = std::to_string(total);
  meta.strings["illum/sppRequested"] = std::to_string(total);
  meta.strings["illum/samplesDone"] = std::to_string(merged.minCount());
  meta.strings["illum/samplesTotal"] = std::to_string(merged.totalSamples());
  meta.strings["illum/region"] = fmt::format("0 0 {} {}", width, height);
  meta.strings["illum/samples"] = fmt::format("0 {}", total);
  meta.strings["illum/renderSeconds"] = fmt::format("{:.3f}", seconds);
  meta.strings.erase("illum/stoppedBy");
  meta.samplesPerPixel = int(total);
  meta.renderTimeSeconds = float(seconds);
  ExrWriteOptions wopt;
  wopt.half = opt.half;
  if (std::string err = writeExr(opt.output, merged.resolve(aovMask), width, height, meta, wopt);
      !err.empty()) {
    std::cerr << "illum merge: error: " << err << '\n';
    return kExitWrite;
  }
  if (!opt.quiet)
    std::cerr << fmt::format("merged {} part(s) into {}: {}x{}, {} spp\n", parts.size(), opt.output,
                             width, height, total);
  return kExitOk;
}

}  // namespace illum
