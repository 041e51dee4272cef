// `illum farm status WORK_DIR`: every part of a farm render, from its EXR header (rewritten by
// the part every --write-every seconds) and from Slurm (squeue, else sacct), then one
// progress bar over all the samples.
#include <fmt/format.h>

#include <iostream>

#include "app/cli.h"
#include "app/commands.h"
#include "app/farm_plan.h"
#include "app/slurm.h"

namespace fs = std::filesystem;

namespace illum {

int runFarmStatus(const FarmStatusOptions& opt) {
  StoredFarm stored;
  FarmPlan plan;
  std::error_code ec;
  std::string err;
  if (!fs::exists(opt.workDir, ec))
    err = fmt::format("{}: no such folder", opt.workDir);
  else if (!fs::is_directory(opt.workDir, ec))
    err = fmt::format("{} is not a folder: give the farm's work directory", opt.workDir);
  if (err.empty()) err = readPlanFile(opt.workDir, stored);
  if (err.empty()) err = planFromStored(opt.workDir, stored, plan);
  if (!err.empty()) {
    std::cerr << "illum farm status: error: " << err << '\n';
    return kExitLoad;
  }
  // Each part's job: the latest submission that included it.
  std::map<int, std::string> jobOf;
  std::vector<std::string> ids;
  for (const FarmSubmission& s : stored.submissions) {
    if (!s.arrayJob.empty()) ids.push_back(s.arrayJob);
    ids.push_back(s.mergeJob);
    for (int i : s.parts) jobOf[i] = s.arrayJob + "_" + std::to_string(i);
  }
  std::string slurmError;
  const auto jobs = slurmJobs(ids, &slurmError);

  std::cout << fmt::format("farm {}: {} -> {}\n", plan.workDir.string(), plan.scene.string(),
                           plan.output.string());
  std::cout << fmt::format("{} part(s): {} tile(s) x {} sample chunk(s), {}x{}, {} spp\n",
                           plan.parts.size(), plan.tiles, plan.chunks, plan.width, plan.height,
                           plan.spp);
  std::cout << fmt::format("{:>5}  {:<21} {:<13} {:<11} {:<10} {:>6}  {}\n", "PART", "REGION",
                           "SAMPLES", "JOB", "SLURM", "DONE", "HOST");
  uint64_t done = 0, total = 0;
  int complete = 0, running = 0;
  for (const FarmPart& p : plan.parts) {
    const PartState s = readPartState(plan, p);
    const uint64_t n = p.samples();
    const uint64_t got = s.complete ? n : std::min(s.samplesDone, n);
    done += got;
    total += n;
    complete += s.complete;
    std::string job = jobOf.count(p.index) ? jobOf[p.index] : "-";
    std::string state = "-";
    if (auto it = jobs.find(job); it != jobs.end()) {
      state = it->second.state;
      running += state == "RUNNING";
    }
    const std::string region =
        fmt::format("[{},{})x[{},{})", p.region.x0, p.region.x1, p.region.y0, p.region.y1);
    const std::string done = s.complete ? "100%"
                             : s.exists ? fmt::format("{:.0f}%", 100.0 * double(got) / double(n))
                                        : "-";
    std::cout << fmt::format("{:>5}  {:<21} {:<13} {:<11} {:<10} {:>6}  {}{}\n", p.index, region,
                             fmt::format("{}:{}", p.sampleBegin, p.sampleEnd), job, state, done,
                             s.host.empty() ? "-" : s.host,
                             s.error.empty() ? "" : "  (" + s.error + ")");
  }
  if (!stored.submissions.empty()) {
    const std::string& merge = stored.submissions.back().mergeJob;
    std::string state = "?";
    if (auto it = jobs.find(merge); it != jobs.end())
      state = it->second.state + (it->second.reason.empty() || it->second.reason == "None"
                                      ? ""
                                      : " (" + it->second.reason + ")");
    std::cout << fmt::format("merge: job {} {}\n", merge, state);
  } else {
    std::cout << "merge: not submitted\n";
  }
  if (!slurmError.empty())
    std::cout << fmt::format("(no job states from Slurm: {}; the table comes from the files)\n",
                             slurmError);
  const double share = total ? double(done) / double(total) : 0;
  constexpr int kWidth = 40;
  const int filled = int(share * kWidth + 1e-9);
  std::cout << fmt::format(
      "[{}{}] {:5.1f}%  {}/{} parts complete, {} running\n", std::string(size_t(filled), '#'),
      std::string(size_t(kWidth - filled), '.'), 100 * share, complete, plan.parts.size(), running);
  return kExitOk;
}

}  // namespace illum
