#include "app/farm_cli.h"

#include <fmt/format.h>

#include <iostream>

#include "app/cli.h"
#include "app/commands.h"
#include "app/number_checks.h"
#include "app/shorthands.h"

namespace illum {

struct FarmCli {
  CLI::App *farm = nullptr, *slurm = nullptr, *status = nullptr;
  FarmSlurmOptions options;
  FarmStatusOptions statusOptions;
  Shorthands shorthand;
  std::vector<std::string> sets, searchPaths;
  std::string aovs;
  double clampIndirect = 0, noiseThreshold = 0;
  int adaptiveMinSpp = 0, passSpp = 0;
  bool allowOutside = false, strict = false, half = false;
};

namespace {

// farm --help lists both subcommands' codes, in the words of their own --help.
const char* kSlurmExitCodes =
    "0 submitted (with --wait: merged), 1 usage error, 2 scene load error or a work\n"
    "directory of another render, 3 nothing submitted (sbatch missing or refused, or parts of\n"
    "an earlier submission still queued) or, with --wait, a part failed so the merge could\n"
    "not run, 4 an output that cannot be written; with --wait, else the merge's own exit code\n"
    "(2 parts refused, 4 write error).";
const char* kStatusExitCodes = "0 shown, 1 usage error, 2 not a farm work directory.";

}  // namespace

std::shared_ptr<FarmCli> addFarmCommands(CLI::App& app) {
  auto f = std::make_shared<FarmCli>();
  FarmSlurmOptions& o = f->options;
  f->farm = app.add_subcommand(
      "farm", "Render one image as parts on a cluster's scheduler and merge them exactly");
  f->farm->require_subcommand(1);
  f->farm->footer(std::string("Exit codes of farm slurm: ") + kSlurmExitCodes +
                  "\nExit codes of farm status: " + kStatusExitCodes);
  auto* s = f->slurm = f->farm->add_subcommand(
      "slurm", "Submit the parts as a Slurm job array and a merge job that depends on it");
  s->add_option("scene", o.scene, "Scene file (.toml) or bare .obj, on a shared filesystem")
      ->required();
  s->add_option("-o,--output", o.output, "The merged EXR")->required();
  s->add_option("--tiles", o.tiles, "Split the image into N tiles (as render --tile K/N)")
      ->check(CLI::Range(1, 100000));
  s->add_option("--sample-chunks", o.chunks,
                "Split the samples into N ranges (as render --samples A:B)")
      ->check(CLI::Range(1, 1 << 24));
  s->add_option("--work-dir", o.workDir,
                "Shared directory for the parts, checkpoints, logs and scripts (default: "
                "OUTPUT.farm)");
  s->add_option("--partition", o.sbatch.partition, "sbatch --partition");
  s->add_option("--account", o.sbatch.account, "sbatch --account");
  s->add_option("--time", o.sbatch.time, "sbatch --time, per job (e.g. 2:00:00)");
  s->add_option("--mem", o.sbatch.mem, "sbatch --mem, per job (e.g. 8G)");
  s->add_option("--cpus-per-task", o.sbatch.cpusPerTask,
                "sbatch --cpus-per-task; each part renders with that many threads")
      ->check(CLI::Range(1, 4096));
  s->add_option("--sbatch-arg", o.sbatch.extra,
                "Any other sbatch option for both jobs, one per use: --sbatch-arg=--qos=long")
      ->allow_extra_args(false);
  s->add_option("--job-name", o.sbatch.jobName, "sbatch --job-name (default: illum-<output>)");
  s->add_flag("--dry-run", o.dryRun, "Print the batch scripts and sbatch commands; submit nothing");
  s->add_flag("--wait", o.wait, "Wait for the merge and exit with its status");
  s->add_flag("--resume", o.resume,
              "Continue the farm in the work directory: submit only the parts not complete");
  s->add_option("--write-every", o.writeEvery,
                "Each part rewrites its EXR and checkpoint every SECONDS (default 30): the "
                "progress farm status shows, and what survives a SIGKILL or a lost node")
      ->check(finitePositive());
  s->add_option("--texture-cache", o.textureCache,
                "ILLUM_TEXTURE_CACHE for the tasks: a directory on each node's local disk");
  s->add_option("--illum-binary", o.illum,
                "The illum the tasks run (default: this one): a path on the cluster's nodes, the "
                "same on every node, so it is not checked here");
  // The render options every part gets.
  Shorthands& sh = f->shorthand;
  s->add_option("--spp", sh.spp, "Samples per pixel (render.spp)")->check(CLI::Range(1, 1 << 24));
  s->add_option("--res", sh.res, "Resolution WxH");
  s->add_option("--seed", sh.seed, "Sampler seed")->check(CLI::Range(0LL, 0xffffffffLL));
  s->add_option("--max-depth", sh.maxDepth, "Maximum path segments")->check(CLI::Range(1, 1024));
  s->add_option("--sampler", sh.sampler, "sobol or independent")
      ->check(CLI::IsMember({"sobol", "independent"}));
  s->add_option("--policy", sh.policy, "physical, classic or blender (as render --policy)")
      ->check(CLI::IsMember({"physical", "classic", "blender"}));
  s->add_option("--set", f->sets, "Override a scene-file key: section.key=value")
      ->take_all()
      ->allow_extra_args(false);
  s->add_option("--search-path", f->searchPaths, "Extra directory to search for MTL/textures")
      ->allow_extra_args(false);
  s->add_option("--aov", f->aovs, "Extra EXR channels (as render --aov)");
  s->add_option("--clamp-indirect", f->clampIndirect, "As render --clamp-indirect")
      ->check(finiteAtLeast(0));
  s->add_option("--noise-threshold", f->noiseThreshold,
                "As render --noise-threshold (tiles only: not with --sample-chunks)")
      ->check(finiteAtLeast(0));
  s->add_option("--adaptive-min-spp", f->adaptiveMinSpp, "As render --adaptive-min-spp")
      ->check(CLI::Range(1, 1 << 24));
  s->add_option("--pass-spp", f->passSpp, "As render --pass-spp")->check(CLI::Range(1, 1 << 24));
  s->add_flag("--allow-outside", f->allowOutside, "As render --allow-outside");
  s->add_flag("--strict", f->strict, "As render --strict");
  s->add_flag("--half", f->half, "Merge into 16-bit half float RGBA");
  s->footer(std::string("Exit codes: ") + kSlurmExitCodes);

  auto* st = f->status = f->farm->add_subcommand(
      "status", "Show each part of a farm render (from its files and Slurm) and the progress");
  st->add_option("work_dir", f->statusOptions.workDir, "The farm's work directory")->required();
  st->footer(std::string("Exit codes: ") + kStatusExitCodes);
  return f;
}

int runFarmCommand(FarmCli& f) {
  if (!f.farm->parsed()) return -1;
  if (f.status->parsed()) return runFarmStatus(f.statusOptions);
  FarmSlurmOptions& o = f.options;
  // An empty value would silently mean the default (or an empty #SBATCH line): refused.
  for (const char* name : {"--work-dir", "--partition", "--account", "--time", "--mem",
                           "--job-name", "--texture-cache", "--illum-binary", "--sbatch-arg",
                           "--res", "--aov", "--search-path", "--set"})
    if (f.slurm->count(name))
      for (const std::string& v : f.slurm->get_option(name)->results())
        if (v.empty()) {
          std::cerr << "illum farm slurm: error: " << name << " needs a value, not ''\n";
          return kExitUsage;
        }
  // (The shorthands --spp, --res, --seed, --max-depth, --sampler and --policy reach the parts
  // as the values they give the scene: runFarmSlurm adds them.)
  std::vector<std::string>& args = o.renderArgs;
  const Shorthands& sh = f.shorthand;
  for (const std::string& v : f.sets) args.insert(args.end(), {"--set", v});
  for (const std::string& v : f.searchPaths) args.insert(args.end(), {"--search-path", v});
  if (!f.aovs.empty()) args.insert(args.end(), {"--aov", f.aovs});
  if (f.clampIndirect > 0)
    args.insert(args.end(), {"--clamp-indirect", fmt::format("{}", f.clampIndirect)});
  if (f.noiseThreshold > 0)
    args.insert(args.end(), {"--noise-threshold", fmt::format("{}", f.noiseThreshold)});
  if (f.adaptiveMinSpp)
    args.insert(args.end(), {"--adaptive-min-spp", std::to_string(f.adaptiveMinSpp)});
  if (f.passSpp) args.insert(args.end(), {"--pass-spp", std::to_string(f.passSpp)});
  if (f.allowOutside) args.push_back("--allow-outside");
  if (f.strict) args.push_back("--strict");
  if (f.half) o.mergeArgs.push_back("--half");
  o.adaptive = f.noiseThreshold > 0;
  RenderOptions& render = o.render;
  render.searchPaths = f.searchPaths;
  render.aovs = f.aovs;
  render.clampIndirect = float(f.clampIndirect);
  render.noiseThreshold = f.noiseThreshold;
  render.adaptiveMinSpp = f.adaptiveMinSpp;
  render.passSpp = f.passSpp;
  render.allowOutside = f.allowOutside;
  render.strict = f.strict;
  o.sets = f.sets;
  if (std::string error; !appendShorthands(sh, o.sets, error)) {
    std::cerr << "illum farm slurm: error: " << error << '\n';
    return kExitUsage;
  }
  return runFarmSlurm(o);
}

}  // namespace illum
