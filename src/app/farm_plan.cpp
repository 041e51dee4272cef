#include "app/farm_plan.h"

#include <fmt/format.h>

#include <charconv>
#include <ctime>
#include <fstream>
#include <sstream>

#include "app/render_parts.h"
#include "app/shell_quote.h"
#include "film/checkpoint.h"
#include "film/exr_io.h"

namespace fs = std::filesystem;

namespace illum {

namespace {

constexpr const char* kPlanHeader = "illum-farm-plan 1";

std::string joinQuoted(const std::vector<std::string>& args) {
  std::string s;
  for (const std::string& a : args) {
    if (!s.empty()) s += ' ';
    s += shellQuote(a);
  }
  return s;
}

bool toInt(const std::string& s, long long& v) {
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return !s.empty() && ec == std::errc() && end == s.data() + s.size();
}

std::string nowText() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

}  // namespace

std::string makeParts(FarmPlan& plan) {
  plan.parts.clear();
  if (plan.tiles < 1 || plan.chunks < 1) return "--tiles and --sample-chunks must be at least 1";
  if (plan.chunks > plan.spp)
    return fmt::format("--sample-chunks {} is more than the {} spp to split", plan.chunks,
                       plan.spp);
  if (int64_t(plan.tiles) * plan.chunks > 100000)
    return fmt::format("{} tiles x {} sample chunks is more than 100000 parts", plan.tiles,
                       plan.chunks);
  for (int t = 0; t < plan.tiles; ++t) {
    PixelRegion region{0, 0, plan.width, plan.height};
    std::string tile;
    if (plan.tiles > 1) {
      tile = fmt::format("{}/{}", t, plan.tiles);
      if (std::string err = tileRegion(tile, plan.width, plan.height, region); !err.empty())
        return err;
    }
    for (int c = 0; c < plan.chunks; ++c) {
      FarmPart p;
      p.index = t * plan.chunks + c;
      p.tile = tile;
      p.sampleBegin = uint32_t(int64_t(c) * plan.spp / plan.chunks);
      p.sampleEnd = uint32_t(int64_t(c + 1) * plan.spp / plan.chunks);
      p.region = region;
      p.file = fmt::format("part-{:04}.exr", p.index);
      plan.parts.push_back(p);
    }
  }
  return {};
}

std::vector<std::pair<std::string, std::string>> planFields(const FarmPlan& plan) {
  return {{"scene", plan.scene.string()},
          {"output", plan.output.string()},
          {"resolution", fmt::format("{}x{}", plan.width, plan.height)},
          {"spp", std::to_string(plan.spp)},
          {"tiles", std::to_string(plan.tiles)},
          {"chunks", std::to_string(plan.chunks)},
          {"render", joinQuoted(plan.renderArgs)}};
}

std::string writePlanFile(const FarmPlan& plan) {
  const fs::path tmp = plan.planFile().string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << kPlanHeader << '\n';
    for (const auto& [k, v] : planFields(plan)) out << k << '=' << v << '\n';
    if (!out) return fmt::format("cannot write {}", tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, plan.planFile(), ec);
  return ec ? fmt::format("cannot write {}: {}", plan.planFile().string(), ec.message())
            : std::string();
}

std::string appendSubmission(const FarmPlan& plan, const FarmSubmission& s) {
  std::ofstream out(plan.planFile(), std::ios::app);
  std::string parts;
  for (int i : s.parts) {
    if (!parts.empty()) parts += ',';
    parts += std::to_string(i);
  }
  out << fmt::format("submission={} {} {} {}\n", s.arrayJob.empty() ? "-" : s.arrayJob, s.mergeJob,
                     parts.empty() ? "-" : parts, s.time.empty() ? nowText() : s.time);
  return out ? std::string() : fmt::format("cannot write {}", plan.planFile().string());
}

std::string readPlanFile(const fs::path& workDir, StoredFarm& out) {
  const fs::path file = workDir / "farm.plan";
  std::ifstream in(file);
  if (!in)
    return fmt::format("{} has no farm.plan: not a work directory of illum farm", workDir.string());
  std::string line;
  if (!std::getline(in, line) || line != kPlanHeader)
    return fmt::format("{} is not an illum farm plan", file.string());
  out = {};
  while (std::getline(in, line)) {
    const size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    if (key != "submission") {
      out.fields[key] = value;
      continue;
    }
    FarmSubmission s;
    std::string parts;
    std::istringstream words(value);
    words >> s.arrayJob >> s.mergeJob >> parts >> s.time;
    if (s.arrayJob == "-") s.arrayJob.clear();
    if (parts != "-")
      for (size_t at = 0; at < parts.size();) {
        size_t comma = parts.find(',', at);
        if (comma == std::string::npos) comma = parts.size();
        long long v = 0;
        if (toInt(parts.substr(at, comma - at), v)) s.parts.push_back(int(v));
        at = comma + 1;
      }
    out.submissions.push_back(s);
  }
  return {};
}

std::string planFromStored(const fs::path& workDir, const StoredFarm& stored, FarmPlan& plan) {
  auto get = [&](const char* key) {
    auto it = stored.fields.find(key);
    return it == stored.fields.end() ? std::string() : it->second;
  };
  long long tiles = 0, chunks = 0, spp = 0;
  int w = 0, h = 0;
  const std::string file = (workDir / "farm.plan").string();
  if (!toInt(get("tiles"), tiles) || !toInt(get("chunks"), chunks) || !toInt(get("spp"), spp) ||
      std::sscanf(get("resolution").c_str(), "%dx%d", &w, &h) != 2)
    return fmt::format("{}: the plan file is damaged", file);
  // The plan file's values, not the user's flags: what is wrong is said in its terms.
  if (tiles < 1 || tiles > 100000 || chunks < 1 || chunks > (1 << 24) || spp < 1 ||
      spp > (1 << 24) || w < 1 || h < 1)
    return fmt::format(
        "{}: the plan file is damaged: tiles={}, chunks={}, spp={}, resolution={}x{} (out of "
        "range)",
        file, tiles, chunks, spp, w, h);
  if (chunks > spp)
    return fmt::format(
        "{}: the plan file is damaged: its chunks={} is more than its spp={} to split", file,
        chunks, spp);
  if (tiles * chunks > 100000)
    return fmt::format(
        "{}: the plan file is damaged: its tiles={} x chunks={} is more than 100000 parts", file,
        tiles, chunks);
  plan = {};
  plan.workDir = fs::absolute(workDir);
  plan.scene = get("scene");
  plan.output = get("output");
  plan.tiles = int(tiles);
  plan.chunks = int(chunks);
  plan.spp = int(spp);
  plan.width = w;
  plan.height = h;
  if (std::string err = makeParts(plan); !err.empty())
    return fmt::format(
        "{}: the plan file is damaged: its tiles={} do not split its {}x{} "
        "image ({})",
        file, tiles, w, h, err);
  return {};
}

std::string planMismatch(const StoredFarm& stored, const FarmPlan& plan) {
  for (const auto& [key, value] : planFields(plan)) {
    auto it = stored.fields.find(key);
    const std::string was = it == stored.fields.end() ? "(none)" : it->second;
    auto shown = [](const std::string& v) { return v.empty() ? std::string("(none)") : v; };
    if (was != value)
      return fmt::format("its {} was {}, this command's is {}", key, shown(was), shown(value));
  }
  return {};
}

PartState readPartState(const FarmPlan& plan, const FarmPart& part) {
  PartState s;
  const fs::path exr = plan.partPath(part);
  std::error_code ec;
  if (!fs::exists(exr, ec)) return s;
  std::map<std::string, std::string> meta;
  if (std::string err = readExrMetadata(exr, meta); !err.empty()) {
    s.error = err;
    return s;
  }
  s.exists = true;
  long long done = 0;
  if (auto it = meta.find("illum/samplesTotal"); it != meta.end() && toInt(it->second, done))
    s.samplesDone = uint64_t(done);
  // Complete: the EXR says so and the checkpoint the merge reads is there beside it.
  s.complete = meta["illum/complete"] == "true" && fs::exists(checkpointPath(exr), ec);
  s.host = meta["illum/host"];
  s.jobId = meta["illum/jobId"];
  return s;
}

std::string arraySpec(const std::vector<int>& indices) {
  std::string s;
  for (size_t i = 0; i < indices.size();) {
    size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    if (!s.empty()) s += ',';
    s += j == i ? std::to_string(indices[i]) : fmt::format("{}-{}", indices[i], indices[j]);
    i = j + 1;
  }
  return s;
}

}  // namespace illum
