// `illum farm slurm`: one render as a Slurm job array of parts plus a merge job (README,
// Rendering on a cluster). The split, the scripts and the plan file are in farm_plan.h and
// farm_scripts.h; Slurm is asked through its own commands (slurm.h).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <set>
#include <thread>

#include "app/cli.h"
#include "app/commands.h"
#include "app/farm_plan.h"
#include "app/farm_scripts.h"
#include "app/output_checks.h"
#include "app/read_roots.h"
#include "app/scene_setup.h"
#include "app/shell_quote.h"
#include "app/slurm.h"
#include "core/diagnostics.h"
#include "film/exr_io.h"
#include "integrators/renderer.h"

namespace fs = std::filesystem;

namespace illum {

namespace {

int usage(const std::string& why) {
  std::cerr << "illum farm slurm: error: " << why << '\n';
  return kExitUsage;
}

int failed(int code, const std::string& why) {
  std::cerr << "illum farm slurm: error: " << why << '\n';
  return code;
}

std::string commandText(const std::vector<std::string>& argv) {
  std::string s;
  for (const std::string& a : argv) {
    const bool plain = a.find_first_not_of(
                           "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                           "0123456789-_=:/.,+@%") == std::string::npos;
    s += (s.empty() ? "" : " ") + (plain && !a.empty() ? a : shellQuote(a));
  }
  return s;
}

bool writeFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  return bool(out);
}

double pollSeconds() {
  const char* e = std::getenv("ILLUM_FARM_POLL_SECONDS");
  const double s = e ? std::atof(e) : 0;
  return s > 0 ? s : 2.0;
}

// Whether the merged output exists and says it is complete.
bool outputMerged(const fs::path& output) {
  std::map<std::string, std::string> meta;
  return readExrMetadata(output, meta).empty() && meta["illum/complete"] == "true" &&
         meta.count("illum/mergedFrom");
}

// --wait: until the merge job ends. Returns the exit code of the farm command.
int waitForMerge(const FarmPlan& plan, const std::string& arrayJob, const std::string& mergeJob) {
  std::string last;
  bool released = false;
  int unknown = 0;
  for (;;) {
    std::vector<std::string> ids = {mergeJob};
    if (!arrayJob.empty()) ids.push_back(arrayJob);
    std::string error;
    const auto jobs = slurmJobs(ids, &error);
    const auto it = jobs.find(mergeJob);
    // Parts: how many are done, running, waiting.
    int complete = 0;
    for (const FarmPart& p : plan.parts) complete += readPartState(plan, p).complete;
    int running = 0, pending = 0;
    for (const auto& [id, job] : jobs) {
      if (id == mergeJob) continue;
      if (job.state == "RUNNING")
        ++running;
      else if (slurmActive(job.state))
        ++pending;
    }
    const std::string state = it == jobs.end() ? "" : it->second.state;
    const std::string line =
        fmt::format("illum farm: {}/{} parts complete, {} running, {} waiting; merge {}{}",
                    complete, plan.parts.size(), running, pending, state.empty() ? "?" : state,
                    it == jobs.end() || it->second.reason.empty() || it->second.reason == "None"
                        ? ""
                        : " (" + it->second.reason + ")");
    if (line != last) std::cerr << line << '\n';
    last = line;
    if (it == jobs.end()) {
      // Gone from the controller and no accounting: the output tells.
      if (++unknown >= 3) {
        if (outputMerged(plan.output)) return kExitOk;
        return failed(kExitRender, fmt::format("Slurm no longer knows merge job {} ({}) and {} "
                                               "is not merged",
                                               mergeJob, error.empty() ? "purged" : error,
                                               plan.output.string()));
      }
    } else {
      unknown = 0;
      const SlurmJob& m = it->second;
      if (m.state == "COMPLETED") {
        std::cerr << fmt::format("illum farm: merged {}\n", plan.output.string());
        return kExitOk;
      }
      if (!slurmActive(m.state)) {
        const int code = slurmExitCode(mergeJob);
        std::cerr << fmt::format(
            "illum farm slurm: error: merge job {} ended {} (exit {}); its log: {}\n", mergeJob,
            m.state, code, (plan.logDir() / "merge.log").string());
        return code > 0 && code < 128 ? code : kExitRender;
      }
      if (m.reason == "DependencyNeverSatisfied" && running == 0 && pending == 0) {
        // A part failed or was cancelled. If it was requeued and finished since, every part is
        // complete and the merge may go (Slurm keeps the dependency failed once a task was
        // cancelled); otherwise say which parts are missing.
        if (complete == int(plan.parts.size()) && !released) {
          if (std::string err = slurmReleaseDependency(mergeJob); !err.empty())
            return failed(kExitRender, err);
          std::cerr << fmt::format(
              "illum farm: every part is complete (a task was requeued after it failed or was "
              "cancelled): released merge job {}\n",
              mergeJob);
          released = true;
        } else if (!released) {
          std::string missing;
          for (const FarmPart& p : plan.parts)
            if (!readPartState(plan, p).complete)
              missing += (missing.empty() ? "" : ", ") + std::to_string(p.index);
          return failed(kExitRender,
                        fmt::format("parts {} failed, so merge job {} cannot run; see "
                                    "`illum farm status {}` and the logs in {}, then re-run "
                                    "with --resume",
                                    missing, mergeJob, shellQuote(plan.workDir.string()),
                                    plan.logDir().string()));
        }
      }
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(pollSeconds()));
  }
}

}  // namespace

int runFarmSlurm(const FarmSlurmOptions& opt) {
  FarmPlan plan;
  // The split needs the resolution and spp, from the scene file and the options.
  SceneDescription d;
  try {
    d = loadSceneDescription(opt.scene, {});
  } catch (const std::exception& e) {
    return failed(kExitLoad, e.what());
  }
  try {
    d = loadSceneDescription(opt.scene, opt.sets);
  } catch (const std::exception& e) {
    return usage(fmt::format("in --set/shorthand options: {}", e.what()));
  }
  // What every part's `illum render` would refuse is refused here, with its message and code,
  // rather than by each task on the cluster.
  if (std::string error; int code = checkRenderOptions(opt.render, d, error))
    return failed(code, error);
  // The merge job writes -o: an EXR (merge writes no other format), where render could write
  // it (a writable place, not a folder).
  if (lowerExtension(opt.output) != ".exr")
    return usage(
        fmt::format("-o {}: the farm's output is the merged EXR (merge writes only EXR); "
                    "make a PNG from it afterwards",
                    opt.output));
  const OutputPlan outputs = planOutputs(opt.output, "", true, d);
  if (const OutputProblem p = checkOutputs(outputs, d, opt.render.allowOutside);
      p.exitCode != kExitOk)
    return failed(p.exitCode, p.message);
  // The scene is loaded once here, as every part would load it: its load errors, --strict and
  // an output over one of its inputs (an EXR texture or environment map) are refused before
  // anything is submitted, not by every task on the cluster.
  {
    PreparedScene scene;
    scene.description = d;
    Diagnostics diagnostics;
    if (int rc =
            loadSceneForRender(opt.render, outputs, false, "illum farm slurm", scene, diagnostics))
      return rc;
  }
  std::error_code ec;
  const RenderSettings rs = renderSettings(d.render);
  plan.scene = fs::absolute(opt.scene);
  plan.output = fs::absolute(opt.output);
  plan.workDir = fs::absolute(opt.workDir.empty() ? opt.output + ".farm" : opt.workDir);
  plan.cwd = fs::current_path();
  plan.illum = opt.illum.empty() ? fs::read_symlink("/proc/self/exe", ec) : fs::absolute(opt.illum);
  plan.tiles = opt.tiles;
  plan.chunks = opt.chunks;
  plan.spp = rs.spp;
  plan.width = rs.width;
  plan.height = rs.height;
  // The settings the shorthands stand for, as this scene file and --set give them, whether or
  // not they were on the command line: every part renders with the same, and a --resume that
  // spells a default (--seed 0) is the same render, not another.
  plan.renderArgs = {"--spp",       std::to_string(rs.spp),
                     "--res",       fmt::format("{}x{}", rs.width, rs.height),
                     "--seed",      std::to_string(d.render.seed),
                     "--max-depth", std::to_string(d.render.maxDepth),
                     "--sampler",   d.render.sampler,
                     "--policy",    d.render.policy};
  plan.renderArgs.insert(plan.renderArgs.end(), opt.renderArgs.begin(), opt.renderArgs.end());
  plan.mergeArgs = opt.mergeArgs;
  plan.writeEvery = opt.writeEvery;
  plan.textureCache = opt.textureCache;
  plan.sbatch = opt.sbatch;
  if (opt.adaptive && opt.chunks > 1)
    return usage(
        "--noise-threshold cannot be combined with --sample-chunks (pixels stop at "
        "different counts, so sample ranges would not add up): split into --tiles");
  if (std::string err = makeParts(plan); !err.empty()) return usage(err);
  // Newlines cannot be written into a batch script's lines, and a backslash turns off sbatch's
  // log name patterns.
  for (const std::string& text :
       {plan.workDir.string(), plan.cwd.string(), plan.output.string(), plan.scene.string()})
    if (text.find_first_of("\n\r") != std::string::npos ||
        (text.find('\\') != std::string::npos && text != plan.scene.string()))
      return usage(
          fmt::format("the path '{}' has a newline or backslash, which batch scripts "
                      "cannot carry; choose another --work-dir or output",
                      text));
  // Nor any other control character: sbatch would read an #SBATCH line's newline or tab as
  // a word break, and the tasks would get another value than the one given.
  auto control = [](const std::string& v) {
    return std::any_of(v.begin(), v.end(),
                       [](char c) { return (unsigned char)c < 0x20 || c == 0x7f; });
  };
  const SbatchSettings& sb = plan.sbatch;
  std::vector<std::pair<std::string, std::string>> values = {
      {"--partition", sb.partition},
      {"--account", sb.account},
      {"--time", sb.time},
      {"--mem", sb.mem},
      {"--job-name", sb.jobName},
      {"--texture-cache", plan.textureCache},
      {"--illum-binary", plan.illum.string()}};
  for (const std::string& a : sb.extra) values.emplace_back("--sbatch-arg", a);
  for (const std::string& a : plan.renderArgs) values.emplace_back("the render options", a);
  for (const auto& [name, value] : values)
    if (control(value))
      return usage(
          fmt::format("{} '{}' has a control character (a newline, tab, ...), which "
                      "batch scripts cannot carry",
                      name, printable(value)));

  // The work directory: new, or (--resume) this same render's.
  std::vector<int> todo;
  StoredFarm stored;
  const bool exists = fs::exists(plan.planFile(), ec);
  if (exists && !opt.resume)
    return usage(
        fmt::format("{} already holds a farm render: add --resume to continue it, or "
                    "choose another --work-dir",
                    plan.workDir.string()));
  if (exists) {
    if (std::string err = readPlanFile(plan.workDir, stored); !err.empty())
      return failed(kExitLoad, err);
    if (std::string why = planMismatch(stored, plan); !why.empty())
      return failed(kExitLoad,
                    fmt::format("{} holds another farm render: {}", plan.workDir.string(), why));
    // Parts of earlier submissions that Slurm still runs or holds are not submitted twice.
    std::vector<std::string> ids;
    for (const FarmSubmission& s : stored.submissions)
      if (!s.arrayJob.empty()) ids.push_back(s.arrayJob);
    const auto jobs = slurmJobs(ids);
    std::string active;
    for (const auto& [id, job] : jobs)
      if (slurmActive(job.state) && id.find('_') != std::string::npos)
        active += (active.empty() ? "" : ", ") + id + " " + job.state;
    if (!active.empty())
      return failed(kExitRender,
                    fmt::format("parts of an earlier submission are still queued or running ({}): "
                                "wait for them or scancel them, then --resume",
                                active));
  }
  for (const FarmPart& p : plan.parts)
    if (!opt.resume || !readPartState(plan, p).complete) todo.push_back(p.index);
  const bool merged = opt.resume && todo.empty() && outputMerged(plan.output);
  if (merged) {
    std::cout << fmt::format(
        "illum farm: all {} parts are complete and {} is merged: nothing to "
        "submit\n",
        plan.parts.size(), plan.output.string());
    return kExitOk;
  }

  const int number = int(stored.submissions.size()) + 1;
  const fs::path partsFile = plan.scriptDir() / fmt::format("parts-{}.sbatch", number);
  const fs::path mergeFile = plan.scriptDir() / fmt::format("merge-{}.sbatch", number);
  const std::string parts = todo.empty() ? std::string() : partsScript(plan, todo);
  const std::string merge = mergeScript(plan);
  if (opt.dryRun) {
    std::cout << fmt::format(
        "# illum farm slurm --dry-run: {} of {} parts to submit ({} tile(s) x {} sample "
        "chunk(s)); nothing was written or submitted.\n",
        todo.size(), plan.parts.size(), plan.tiles, plan.chunks);
    if (!todo.empty()) std::cout << "#### " << partsFile.string() << '\n' << parts;
    std::cout << "#### " << mergeFile.string() << '\n' << merge;
    std::cout << "#### submit\n";
    if (!todo.empty()) {
      std::cout << "parts_job=$(" << commandText(sbatchPartsCommand(partsFile.string())) << ")\n";
      // The dependency is the parts job's id, which the shell takes from sbatch's answer.
      std::string line = commandText(sbatchMergeCommand(mergeFile.string(), "PARTS_JOB"));
      const std::string placeholder = "afterok:PARTS_JOB";
      line.replace(line.find(placeholder), placeholder.size(), "afterok:\"${parts_job%%;*}\"");
      std::cout << line << '\n';
    } else {
      std::cout << commandText(sbatchMergeCommand(mergeFile.string(), "")) << '\n';
    }
    return kExitOk;
  }

  // What this run creates, so that a run that submits nothing leaves nothing behind: a re-run
  // of the same command (or a corrected one) must not find a work directory in its way.
  std::vector<fs::path> created;
  auto undo = [&]() {
    const bool madeDir = !created.empty() && created.front() == plan.workDir;
    std::error_code ignored;
    for (auto it = created.rbegin(); it != created.rend(); ++it) fs::remove(*it, ignored);
    return madeDir ? fmt::format("; removed the work directory {} this run created",
                                 plan.workDir.string())
                   : fmt::format("; removed what this run wrote into {}", plan.workDir.string());
  };
  for (const fs::path& dir :
       {plan.workDir, plan.workDir / "parts", plan.logDir(), plan.scriptDir()}) {
    const bool made = fs::create_directories(dir, ec);
    if (ec)
      return failed(kExitWrite,
                    fmt::format("cannot create {}: {}{}", dir.string(), ec.message(), undo()));
    if (made) created.push_back(dir);
  }
  if (!exists) {
    if (std::string err = writePlanFile(plan); !err.empty())
      return failed(kExitWrite, err + undo());
    created.push_back(plan.planFile());
  }
  if (!todo.empty()) created.push_back(partsFile);
  created.push_back(mergeFile);
  if ((!todo.empty() && !writeFile(partsFile, parts)) || !writeFile(mergeFile, merge))
    return failed(kExitWrite, fmt::format("cannot write the scripts in {}{}",
                                          plan.scriptDir().string(), undo()));
  // An earlier merge that still waits (on parts that failed) would merge into the output
  // while this submission's parts render: it goes.
  for (const FarmSubmission& s : stored.submissions) {
    const auto jobs = slurmJobs({s.mergeJob});
    if (auto it = jobs.find(s.mergeJob); it != jobs.end() && slurmActive(it->second.state)) {
      if (std::string err = slurmCancel(s.mergeJob); !err.empty())
        return failed(kExitRender, err + undo());
      std::cerr << fmt::format("illum farm: cancelled the earlier merge job {}\n", s.mergeJob);
    }
  }

  FarmSubmission sub;
  sub.parts = todo;
  if (!todo.empty())
    if (std::string err = sbatchSubmit(sbatchPartsCommand(partsFile.string()), sub.arrayJob);
        !err.empty())
      return failed(kExitRender, fmt::format("{}: nothing was submitted{}", err, undo()));
  if (std::string err =
          sbatchSubmit(sbatchMergeCommand(mergeFile.string(), sub.arrayJob), sub.mergeJob);
      !err.empty()) {
    // The parts without their merge are cancelled again; if that fails they may still run and
    // write into the work directory, which then stays.
    if (sub.arrayJob.empty())
      return failed(kExitRender, fmt::format("{}: nothing was submitted{}", err, undo()));
    if (std::string cancel = slurmCancel(sub.arrayJob); !cancel.empty())
      return failed(kExitRender, fmt::format("{}; and the parts job {} could not be cancelled: {}",
                                             err, sub.arrayJob, cancel));
    return failed(kExitRender, fmt::format("{} (the parts job {} was cancelled again){}", err,
                                           sub.arrayJob, undo()));
  }
  if (std::string err = appendSubmission(plan, sub); !err.empty())
    std::cerr << "illum farm slurm: warning: " << err << '\n';
  if (!todo.empty())
    std::cout << fmt::format("parts job {} (array {}: {} of {} parts)\n", sub.arrayJob,
                             arraySpec(todo), todo.size(), plan.parts.size());
  std::cout << fmt::format("merge job {}{}\n", sub.mergeJob,
                           sub.arrayJob.empty() ? "" : " (afterok:" + sub.arrayJob + ")");
  std::cout << fmt::format("status: illum farm status {}\n", shellQuote(plan.workDir.string()));
  std::cout.flush();
  if (!opt.wait) return kExitOk;
  return waitForMerge(plan, sub.arrayJob, sub.mergeJob);
}

}  // namespace illum
