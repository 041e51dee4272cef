// What `illum farm` splits a render into (README, Rendering on a cluster): parts that are tiles
// (`--tile K/N`), sample ranges (`--samples A:B`) or both, each rendered by one `illum render`
// into the work directory and merged exactly by `illum merge`; and the plan file that records
// the split and every submission, so that `illum farm status` and `--resume` find them again.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "film/film.h"

namespace illum {

// Options that go to sbatch for every job (parts and merge).
struct SbatchSettings {
  std::string partition, account, time, mem, jobName;
  int cpusPerTask = 0;             // 0: not given (the site's default)
  std::vector<std::string> extra;  // --sbatch-arg, each one sbatch argument
};

struct FarmPart {
  int index = 0;     // the array task id
  std::string tile;  // "K/N", or "" for the whole image
  uint32_t sampleBegin = 0, sampleEnd = 0;
  PixelRegion region;
  std::string file;  // "part-0003.exr", in <work dir>/parts
  uint64_t samples() const {
    return uint64_t(region.x1 - region.x0) * uint64_t(region.y1 - region.y0) *
           uint64_t(sampleEnd - sampleBegin);
  }
};

struct FarmPlan {
  std::filesystem::path scene, output, workDir, cwd, illum;  // all absolute
  int tiles = 1, chunks = 1, spp = 0, width = 0, height = 0;
  std::vector<std::string> renderArgs;  // given to every part's `illum render`
  std::vector<std::string> mergeArgs;   // given to `illum merge`
  double writeEvery = 30;               // parts rewrite their EXR and checkpoint this often
  std::string textureCache;             // ILLUM_TEXTURE_CACHE for the tasks ("" = inherited)
  SbatchSettings sbatch;
  std::vector<FarmPart> parts;

  std::filesystem::path partPath(const FarmPart& p) const { return workDir / "parts" / p.file; }
  std::filesystem::path logDir() const { return workDir / "logs"; }
  std::filesystem::path scriptDir() const { return workDir / "scripts"; }
  std::filesystem::path planFile() const { return workDir / "farm.plan"; }
};

// Sample chunk c of n covers [floor(c * spp / n), floor((c + 1) * spp / n)).
// Fills plan.parts from tiles, chunks, spp and the resolution, tile-major (part index =
// tile * chunks + chunk). Returns "" or a usage message.
std::string makeParts(FarmPlan& plan);

// One submission of parts (an array job) and the merge job that depends on it.
struct FarmSubmission {
  std::string arrayJob;  // "" when every part was already complete
  std::string mergeJob;
  std::vector<int> parts;
  std::string time;
};

// The plan file: `key=value` lines naming what decides the parts (scene, output, tiles,
// chunks, spp, resolution, render arguments), then one `submission=` line per submission.
struct StoredFarm {
  std::map<std::string, std::string> fields;
  std::vector<FarmSubmission> submissions;
};
// In the order they are compared and written: where, then the split, then the render.
std::vector<std::pair<std::string, std::string>> planFields(const FarmPlan& plan);
std::string writePlanFile(const FarmPlan& plan);  // a new plan file; "" or an error
std::string appendSubmission(const FarmPlan& plan, const FarmSubmission& s);
std::string readPlanFile(const std::filesystem::path& workDir, StoredFarm& out);
// The plan a stored farm describes (enough for status: paths, split and parts).
std::string planFromStored(const std::filesystem::path& workDir, const StoredFarm& stored,
                           FarmPlan& plan);
// "" when `stored` describes the same render and split as `plan`; else the first difference.
std::string planMismatch(const StoredFarm& stored, const FarmPlan& plan);

// A part as its EXR's header says (parts rewrite it every --write-every seconds).
struct PartState {
  bool exists = false, complete = false;
  uint64_t samplesDone = 0;  // samples taken in the part's pixels
  std::string host, jobId, error;
};
PartState readPartState(const FarmPlan& plan, const FarmPart& part);

// "0-3,7,9-10": the array indices for sbatch --array.
std::string arraySpec(const std::vector<int>& indices);

}  // namespace illum
