#include "app/farm_scripts.h"

#include <fmt/format.h>

#include "app/shell_quote.h"

namespace illum {

namespace {

std::string directive(const std::string& option, const std::string& value) {
  return fmt::format("#SBATCH --{}={}\n", option, sbatchQuote(value));
}

// `log`: a file name pattern for sbatch (see sbatchFilePattern).
std::string commonDirectives(const FarmPlan& plan, const std::string& name,
                             const std::string& log) {
  const SbatchSettings& s = plan.sbatch;
  std::string d = directive("job-name", name);
  d += directive("output", log);
  d += directive("chdir", plan.cwd.string());
  if (!s.partition.empty()) d += directive("partition", s.partition);
  if (!s.account.empty()) d += directive("account", s.account);
  if (!s.time.empty()) d += directive("time", s.time);
  if (!s.mem.empty()) d += directive("mem", s.mem);
  if (s.cpusPerTask > 0) d += directive("cpus-per-task", std::to_string(s.cpusPerTask));
  for (const std::string& a : s.extra) d += "#SBATCH " + sbatchQuote(a) + "\n";
  return d;
}

std::string words(const std::vector<std::string>& args) {
  std::string s;
  for (const std::string& a : args) {
    s += ' ';
    s += shellQuote(a);
  }
  return s;
}

std::string baseName(const FarmPlan& plan) {
  return plan.sbatch.jobName.empty() ? "illum-" + plan.output.stem().string() : plan.sbatch.jobName;
}

}  // namespace

std::string partsScript(const FarmPlan& plan, const std::vector<int>& parts) {
  std::string s = "#!/bin/bash\n";
  s += fmt::format(
      "# illum farm: {} of the {} parts of {} ({} tile(s) x {} sample chunk(s), {} spp,\n"
      "# {}x{}); array task i renders part i into the work directory and resumes from its\n"
      "# checkpoint, so a requeued (preempted, failed, cancelled) task goes on where it stopped.\n",
      parts.size(), plan.parts.size(), plan.scene.string(), plan.tiles, plan.chunks, plan.spp,
      plan.width, plan.height);
  // Logs are named by the task id in 4 digits (%4a); the directory is taken literally.
  s += commonDirectives(plan, baseName(plan),
                        sbatchFilePattern(plan.logDir().string() + "/") + "part-%4a.log");
  s += fmt::format("#SBATCH --array={}\n", arraySpec(parts));
  s += "#SBATCH --requeue\n#SBATCH --open-mode=append\n";
  s += "set -euo pipefail\n";
  s += "case \"$SLURM_ARRAY_TASK_ID\" in\n";
  for (int i : parts) {
    const FarmPart& p = plan.parts[size_t(i)];
    std::vector<std::string> args;
    if (!p.tile.empty()) args.insert(args.end(), {"--tile", p.tile});
    args.insert(args.end(), {"--samples", fmt::format("{}:{}", p.sampleBegin, p.sampleEnd)});
    s += fmt::format("  {}) part=({}); out={} ;;\n", p.index, words(args).substr(1),
                     shellQuote(plan.partPath(p).string()));
  }
  s += "  *) echo \"illum farm: no part $SLURM_ARRAY_TASK_ID in this plan\" >&2; exit 2 ;;\n";
  s += "esac\n";
  s += "# One render thread per CPU Slurm gave the task (never changes the image).\n";
  s += "threads=\"${SLURM_CPUS_PER_TASK:-${SLURM_JOB_CPUS_PER_NODE%%[!0-9]*}}\"\n";
  if (!plan.textureCache.empty())
    s += "export ILLUM_TEXTURE_CACHE=" + shellQuote(plan.textureCache) + "\n";
  s += "echo \"illum farm: part $SLURM_ARRAY_TASK_ID on $(hostname), job "
       "${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}, restart ${SLURM_RESTART_COUNT:-0}\" >&2\n";
  s += fmt::format(
      "exec {} render {} -o \"$out\" \"${{part[@]}}\" --resume --no-preview --write-every {} "
      "--progress lines --threads \"${{threads:-0}}\" --job-id "
      "\"${{SLURM_ARRAY_JOB_ID}}_${{SLURM_ARRAY_TASK_ID}}\"{}\n",
      shellQuote(plan.illum.string()), shellQuote(plan.scene.string()),
      fmt::format("{}", plan.writeEvery), words(plan.renderArgs));
  return s;
}

std::string mergeScript(const FarmPlan& plan) {
  std::string s = "#!/bin/bash\n";
  s += fmt::format("# illum farm: merges the {} parts into {} once every part job succeeded.\n",
                   plan.parts.size(), plan.output.string());
  s += commonDirectives(plan, baseName(plan) + "-merge",
                        sbatchFilePattern((plan.logDir() / "merge.log").string()));
  s += "#SBATCH --open-mode=append\n";
  s += "set -euo pipefail\n";
  s += fmt::format("exec {} merge", shellQuote(plan.illum.string()));
  for (const FarmPart& p : plan.parts) s += " \\\n  " + shellQuote(plan.partPath(p).string());
  s += fmt::format(" \\\n  -o {} --job-id \"$SLURM_JOB_ID\"{}\n", shellQuote(plan.output.string()),
                   words(plan.mergeArgs));
  return s;
}

std::vector<std::string> sbatchPartsCommand(const std::string& script) {
  return {"sbatch", "--parsable", script};
}

std::vector<std::string> sbatchMergeCommand(const std::string& script, const std::string& after) {
  std::vector<std::string> c = {"sbatch", "--parsable"};
  // Not killed when a part fails: a part requeued after a cancel can still satisfy it, and
  // `illum farm slurm --wait` or `--resume` takes care of one Slurm marked as never satisfied.
  if (!after.empty())
    c.insert(c.end(), {"--dependency=afterok:" + after, "--kill-on-invalid-dep=no"});
  c.push_back(script);
  return c;
}

}  // namespace illum
