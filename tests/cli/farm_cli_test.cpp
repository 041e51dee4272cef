// `illum farm` without a cluster: --dry-run's scripts, usage and submission errors, what is
// submitted (through a stand-in sbatch that records its arguments), --resume after some parts
// were rendered by hand, `farm status`, and the part table that merge writes into the EXR.
// The same against a real Slurm cluster: tests/farm.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "app/shell_quote.h"
#include "cli_support.h"
#include "film/exr_io.h"
#include "test_scene.h"

namespace illum {
namespace {

namespace fs = std::filesystem;
using namespace cli_support;
using testing::TempDir;

void writeScene(const TempDir& dir) {
  dir.write("room.mtl", "newmtl wall\nKd 0.7 0.7 0.7\nnewmtl lamp\nKd 0 0 0\nKe 20 20 20\n");
  dir.write("room.obj",
            "mtllib room.mtl\nv -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\n"
            "v 1 1 1\nv -1 1 1\nv -0.3 0.99 -0.3\nv 0.3 0.99 -0.3\nv 0.3 0.99 0.3\n"
            "v -0.3 0.99 0.3\nusemtl wall\nf 1 2 3 4\nf 1 5 6 2\nf 4 3 7 8\nf 2 6 7 3\n"
            "f 1 4 8 5\nusemtl lamp\nf 9 10 11 12\n");
  dir.write("room.toml",
            "obj = \"room.obj\"\n[camera]\nfrom = [0, 0, 3.2]\nto = [0, 0, 0]\nfov = 45\n"
            "[render]\nwidth = 32\nheight = 24\nspp = 8\n");
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The sections of --dry-run's output: "#### NAME" lines, each followed by its text.
std::map<std::string, std::string> sections(const std::string& out) {
  std::map<std::string, std::string> s;
  std::string name;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("#### ", 0) == 0) {
      name = line.substr(5);
      continue;
    }
    if (!name.empty()) s[name] += line + "\n";
  }
  return s;
}

// A directory with a stand-in `sbatch` that appends its arguments (one per line, then "--")
// to calls.txt and answers job ids 101, 102, ... (or fails with `failWith`).
fs::path fakeSlurm(const TempDir& dir, const std::string& failWith = "") {
  const fs::path bin = dir.path() / "fake bin";
  fs::create_directories(bin);
  const std::string calls = shellQuote((bin / "calls.txt").string());
  const std::string counter = shellQuote((bin / "counter").string());
  std::ofstream sbatch(bin / "sbatch");
  sbatch << "#!/bin/bash\nfor a in \"$@\"; do printf '%s\\n' \"$a\"; done >> " << calls
         << "\necho -- >> " << calls << "\n";
  if (!failWith.empty())
    sbatch << "echo " << shellQuote(failWith) << " >&2\nexit 1\n";
  else
    sbatch << "n=$(cat " << counter << " 2>/dev/null || echo 100); n=$((n + 1)); echo $n > "
           << counter << "; echo \"$n;cluster\"\n";
  sbatch.close();
  ::chmod((bin / "sbatch").c_str(), 0755);
  return bin;
}

std::string withPath(const fs::path& bin) {
  return "PATH=" + shellQuote(bin.string()) + ":\"$PATH\"";
}

TEST(FarmCli, DryRunPrintsTheScriptsAndSubmitsNothing) {
  TempDir dir;
  writeScene(dir);
  const fs::path work = dir.path() / "work dir";
  CommandResult r = run("farm slurm room.toml -o 'out/frame.exr' --tiles 4 --work-dir " +
                            shellQuote(work.string()) + " --partition short --dry-run",
                        dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_FALSE(fs::exists(work)) << "a dry run writes nothing";
  auto s = sections(r.output);
  const std::string parts = s[(work / "scripts/parts-1.sbatch").string()];
  const std::string merge = s[(work / "scripts/merge-1.sbatch").string()];
  ASSERT_FALSE(parts.empty()) << r.output;
  ASSERT_FALSE(merge.empty()) << r.output;
  EXPECT_NE(parts.find("#SBATCH --array=0-3\n"), std::string::npos);
  EXPECT_NE(parts.find("#SBATCH --requeue\n"), std::string::npos);
  EXPECT_NE(parts.find("#SBATCH --partition=\"short\"\n"), std::string::npos);
  for (int k = 0; k < 4; ++k)
    EXPECT_NE(parts.find(fmt::format("  {}) part=('--tile' '{}/4' '--samples' '0:8'); ", k, k)),
              std::string::npos)
        << parts;
  EXPECT_NE(parts.find("--resume"), std::string::npos);
  EXPECT_NE(merge.find("merge"), std::string::npos);
  for (int k = 0; k < 4; ++k)
    EXPECT_NE(merge.find(fmt::format("parts/part-{:04}.exr", k)), std::string::npos);
  EXPECT_NE(merge.find(shellQuote((dir.path() / "out/frame.exr").string())), std::string::npos);
  const std::string submit = s["submit"];
  EXPECT_NE(submit.find("parts_job=$(sbatch --parsable"), std::string::npos) << submit;
  EXPECT_NE(submit.find("--dependency=afterok:\"${parts_job%%;*}\""), std::string::npos);

  // Sample chunks: the whole image, samples split.
  r = run("farm slurm room.toml -o out/c.exr --sample-chunks 4 --spp 16 --policy classic --dry-run",
          dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* range : {"0:4", "4:8", "8:12", "12:16"})
    EXPECT_NE(r.output.find(std::string("part=('--samples' '") + range + "')"), std::string::npos)
        << range << r.output;
  EXPECT_EQ(r.output.find("'--tile'"), std::string::npos);
  // The render options pass through, the shorthands as the values they give the scene (the
  // scene file's resolution, the defaults' seed, depth and sampler).
  EXPECT_NE(r.output.find("'--spp' '16' '--res' '32x24' '--seed' '0' '--max-depth' '16' "
                          "'--sampler' 'sobol' '--policy' 'classic'"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("c.exr.farm/scripts/parts-1.sbatch"), std::string::npos)
      << "the work dir defaults to OUTPUT.farm";
}

TEST(FarmCli, UsageAndLoadErrors) {
  TempDir dir;
  writeScene(dir);
  EXPECT_EQ(run("farm slurm room.toml -o o.exr --sample-chunks 9 --dry-run", dir.path()).code, 1)
      << "more chunks than the 8 spp";
  CommandResult r =
      run("farm slurm room.toml -o o.exr --sample-chunks 2 --noise-threshold 0.01 --dry-run",
          dir.path());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("--noise-threshold cannot be combined"), std::string::npos) << r.output;
  EXPECT_EQ(run("farm slurm room.toml -o o.exr --tiles 0 --dry-run", dir.path()).code, 1);
  EXPECT_EQ(run("farm slurm room.toml -o o.exr --res 12 --dry-run", dir.path()).code, 1);
  EXPECT_EQ(run("farm slurm room.toml --dry-run", dir.path()).code, 1) << "no -o";
  EXPECT_EQ(run("farm slurm missing.toml -o o.exr --dry-run", dir.path()).code, 2);
  EXPECT_EQ(run("farm", dir.path()).code, 1);
  r = run("farm status " + shellQuote(dir.path().string()), dir.path());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("no farm.plan"), std::string::npos) << r.output;
}

TEST(FarmCli, StatusSaysWhatIsWrongInItsOwnTerms) {
  TempDir dir;
  writeScene(dir);
  CommandResult r = run("farm status nowhere", dir.path());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("illum farm status: error: nowhere: no such folder"), std::string::npos)
      << r.output;
  r = run("farm status room.toml", dir.path());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("room.toml is not a folder"), std::string::npos) << r.output;
  // A damaged plan: its values are named as the plan file's, not as flags the user gave.
  const std::string head = "illum-farm-plan 1\nscene=/s.toml\noutput=/o.exr\nresolution=32x24\n";
  dir.write("w/farm.plan", head + "spp=4\ntiles=1\nchunks=16777216\nrender=\n");
  r = run("farm status w", dir.path());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("w/farm.plan: the plan file is damaged: its chunks=16777216 is more "
                          "than its spp=4"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("--sample-chunks"), std::string::npos) << r.output;
  dir.write("w/farm.plan", head + "spp=4\ntiles=0\nchunks=1\nrender=\n");
  r = run("farm status w", dir.path());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("the plan file is damaged: tiles=0"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("--tiles"), std::string::npos) << r.output;

  // squeue and sacct there but failing: the note says they failed, not that Slurm was not asked.
  const fs::path bin = fakeSlurm(dir);
  ASSERT_EQ(runWith(withPath(bin), "farm slurm room.toml -o out.exr --tiles 2", dir.path()).code,
            0);
  for (const char* tool : {"squeue", "sacct"}) {
    std::ofstream(bin / tool) << "#!/bin/bash\necho 'slurm_load_jobs error: Unable to contact "
                                 "slurm controller' >&2\nexit 1\n";
    ::chmod((bin / tool).c_str(), 0755);
  }
  r = runWith(withPath(bin), "farm status out.exr.farm", dir.path());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("(no job states from Slurm: squeue failed (exit 1): slurm_load_jobs "
                          "error: Unable to contact slurm controller;"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("not asked"), std::string::npos) << r.output;
}

TEST(FarmCli, FarmHelpGivesEachSubcommandsExitCodes) {
  const std::string farm = run("farm --help").output, slurm = run("farm slurm --help").output,
                    status = run("farm status --help").output;
  EXPECT_EQ(farm.find("3 render failure"), std::string::npos) << farm;
  EXPECT_NE(farm.find("Exit codes of farm slurm: 0 submitted (with --wait: merged), 1 usage "
                      "error"),
            std::string::npos)
      << farm;
  EXPECT_NE(farm.find("Exit codes of farm status: 0 shown, 1 usage error, 2 not a farm work "
                      "directory."),
            std::string::npos)
      << farm;
  EXPECT_NE(slurm.find("Exit codes: 0 submitted (with --wait: merged), 1 usage error"),
            std::string::npos)
      << slurm;
  EXPECT_NE(status.find("Exit codes: 0 shown, 1 usage error, 2 not a farm work directory."),
            std::string::npos)
      << status;
}

// What every part's `illum render` would refuse is refused before anything is written or
// submitted, with render's message and exit code (else each task fails on the cluster).
TEST(FarmCli, RefusesTheRenderOptionsRenderWouldRefuse) {
  TempDir dir;
  writeScene(dir);
  const CommandResult render = run("render room.toml -q -o x.exr --aov bogus", dir.path());
  ASSERT_EQ(render.code, 1) << render.output;
  CommandResult r = run("farm slurm room.toml -o o.exr --aov bogus --dry-run", dir.path());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("illum farm slurm: error: --aov: unknown AOV \"bogus\" (known: "),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("####"), std::string::npos) << "no scripts: " << r.output;
  EXPECT_EQ(run("farm slurm room.toml -o o.exr --aov albedo,depth --dry-run", dir.path()).code, 0);
  // Not a dry run: nothing written.
  r = run("farm slurm room.toml -o o.exr --aov albedo,bogus", dir.path());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_FALSE(fs::exists(dir.path() / "o.exr.farm"));
  // --adaptive-min-spp without --noise-threshold, as render says.
  r = run("farm slurm room.toml -o o.exr --adaptive-min-spp 4 --dry-run", dir.path());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("--adaptive-min-spp is the step of adaptive sampling"), std::string::npos)
      << r.output;
  // The scene file's own output.aovs: a load error (exit 2), as for render.
  dir.write("bad.toml", readFile(dir.path() / "room.toml") + "[output]\naovs = [\"bogus\"]\n");
  ASSERT_EQ(run("render bad.toml -q -o x.exr", dir.path()).code, 2);
  r = run("farm slurm bad.toml -o o.exr --dry-run", dir.path());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("output.aovs: unknown AOV \"bogus\""), std::string::npos) << r.output;
  // An OBJ outside the scene's folders, unless --allow-outside.
  dir.write("sub/out.toml", "obj = \"../room.obj\"\n[render]\nwidth = 8\nheight = 8\nspp = 2\n");
  ASSERT_EQ(run("render out.toml -q -o x.exr", dir.path() / "sub").code, 2);
  r = run("farm slurm out.toml -o o.exr --dry-run", dir.path() / "sub");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_EQ(run("farm slurm out.toml -o o.exr --allow-outside --dry-run", dir.path() / "sub").code,
            0);
}

// What a part's render would refuse about the output and the scene itself is refused before
// anything is submitted, with render's exit code: these all submitted, and the merge (or every
// task) failed on the cluster, or the merge wrote over the scene's environment map.
TEST(FarmCli, RefusesTheOutputsAndScenesRenderWouldRefuse) {
  TempDir dir;
  writeScene(dir);
  ASSERT_EQ(run("render room.toml -q -o sky.exr", dir.path()).code, 0);
  const std::string sky = readFile(dir.path() / "sky.exr");
  dir.write("env.toml", readFile(dir.path() / "room.toml") + "[environment]\nmap = \"sky.exr\"\n");
  fs::create_directories(dir.path() / "folder.exr");
  dir.write("nofaces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  dir.write("warns.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nbogus 1\nf 1 2 3\n");
  const struct {
    const char* args;
    int code;
    const char* message;
  } cases[] = {
      {"env.toml -o sky.exr", 1, "-o sky.exr is the environment map"},
      {"room.toml -o out/f.png", 1, "the farm's output is the merged EXR"},
      {"room.toml -o folder.exr", 4, "cannot write folder.exr: it is a directory"},
      {"room.toml -o /proc/x.exr --work-dir w", 4, "cannot write /proc/x.exr"},
      {"nofaces.obj -o x.exr", 2, "nothing to render"},
      {"warns.obj -o x.exr --strict", 2, "warning(s) and --strict"},
  };
  for (const auto& c : cases) {
    for (const char* dry : {" --dry-run", ""}) {
      const CommandResult r =
          run(std::string("farm slurm ") + c.args + " --tiles 2" + dry, dir.path());
      EXPECT_EQ(r.code, c.code) << c.args << dry << "\n" << r.output;
      EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
      EXPECT_EQ(r.output.find("####"), std::string::npos) << "no scripts: " << r.output;
    }
  }
  EXPECT_EQ(readFile(dir.path() / "sky.exr"), sky);
  for (const char* work : {"sky.exr.farm", "out/f.png.farm", "x.exr.farm", "w"})
    EXPECT_FALSE(fs::exists(dir.path() / work)) << work;
  EXPECT_EQ(run("farm slurm warns.obj -o x.exr --tiles 2 --dry-run", dir.path()).code, 0);
}

// Values the batch scripts cannot carry as given, and empty values that would silently mean
// the default, are usage errors.
TEST(FarmCli, RefusesControlCharactersAndEmptyValues) {
  TempDir dir;
  writeScene(dir);
  // (The test's shell is sh: printf makes the control characters.)
  CommandResult r =
      run("farm slurm room.toml -o o.exr --partition \"$(printf 'a\\nb')\" --dry-run", dir.path());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("--partition 'a\\x0ab' has a control character"), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("####"), std::string::npos) << r.output;
  for (const char* option : {"--account \"$(printf 'x\\ty')\"", "--time \"$(printf '1:00\\r')\"",
                             "--mem \"$(printf '8\\nG')\"", "--job-name \"$(printf 'a\\nb')\"",
                             "--sbatch-arg=\"$(printf '%s\\n%s' --qos=a b)\"",
                             "--texture-cache \"$(printf '/tmp/a\\nb')\""}) {
    r = run(std::string("farm slurm room.toml -o o.exr --dry-run ") + option, dir.path());
    EXPECT_EQ(r.code, 1) << option << r.output;
    EXPECT_NE(r.output.find("has a control character"), std::string::npos) << option << r.output;
  }
  for (const char* option :
       {"--work-dir", "--job-name", "--partition", "--illum-binary", "--sbatch-arg", "--aov"}) {
    r = run(std::string("farm slurm room.toml -o o.exr --dry-run ") + option + " ''", dir.path());
    EXPECT_EQ(r.code, 1) << option << r.output;
    EXPECT_NE(r.output.find(std::string(option) + " needs a value, not ''"), std::string::npos)
        << r.output;
  }
  // --illum-binary names a path on the nodes (README, What must be shared): not checked here,
  // and --help says so.
  r = run("farm slurm room.toml -o o.exr --illum-binary /opt/illum/bin/illum --dry-run",
          dir.path());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("exec '/opt/illum/bin/illum' render"), std::string::npos) << r.output;
  r = run("farm slurm --help", dir.path());
  EXPECT_NE(r.output.find("a path on the cluster's nodes"), std::string::npos) << r.output;
}

TEST(FarmCli, SubmissionFailuresAreExitThree) {
  TempDir dir;
  writeScene(dir);
  const fs::path bin = fakeSlurm(dir, "sbatch: error: invalid partition specified: nope");
  CommandResult r = runWith(withPath(bin), "farm slurm room.toml -o o.exr --tiles 2", dir.path());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("invalid partition specified: nope"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("nothing was submitted; removed the work directory"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir.path() / "o.exr.farm")) << "nothing submitted, nothing left";
  // No sbatch at all.
  r = runWith("PATH=/nonexistent", "farm slurm room.toml -o p.exr --tiles 2", dir.path());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("cannot run sbatch"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.path() / "p.exr.farm"));
  // So a re-run, or one with another fixed setting, goes as if the first never happened.
  const fs::path ok = fakeSlurm(dir);
  r = runWith(withPath(ok), "farm slurm room.toml -o p.exr --tiles 2 --spp 4", dir.path());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("parts job 101"), std::string::npos) << r.output;
  // A work directory the user made beforehand stays, emptied of what the run wrote.
  fs::create_directories(dir.path() / "mine");
  dir.write("mine/keep.txt", "x");
  r = runWith("PATH=/nonexistent", "farm slurm room.toml -o q.exr --work-dir mine", dir.path());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("removed what this run wrote into"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir.path() / "mine/keep.txt"));
  EXPECT_FALSE(fs::exists(dir.path() / "mine/farm.plan"));
  EXPECT_FALSE(fs::exists(dir.path() / "mine/scripts"));
}

TEST(FarmCli, SubmitsTheArrayThenTheMergeAfterItAndResumesOnlyMissingParts) {
  TempDir dir;
  writeScene(dir);
  const fs::path bin = fakeSlurm(dir);
  const std::string farm = "farm slurm room.toml -o out.exr --tiles 2 --sample-chunks 2";
  CommandResult r = runWith(withPath(bin), farm, dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("parts job 101 (array 0-3: 4 of 4 parts)"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("merge job 102 (afterok:101)"), std::string::npos) << r.output;
  const fs::path work = dir.path() / "out.exr.farm";
  std::string calls = readFile(bin / "calls.txt");
  EXPECT_NE(calls.find("--parsable\n" + (work / "scripts/parts-1.sbatch").string() + "\n--\n"),
            std::string::npos)
      << calls;
  EXPECT_NE(calls.find("--dependency=afterok:101\n--kill-on-invalid-dep=no\n" +
                       (work / "scripts/merge-1.sbatch").string()),
            std::string::npos)
      << calls;
  EXPECT_TRUE(fs::exists(work / "scripts/parts-1.sbatch"));
  EXPECT_NE(readFile(work / "farm.plan").find("submission=101 102 0,1,2,3 "), std::string::npos);

  // The same command again: the work dir is taken.
  r = runWith(withPath(bin), farm, dir.path());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("add --resume"), std::string::npos) << r.output;
  // Another render into the same work dir is refused.
  r = runWith(withPath(bin), farm + " --spp 4 --resume", dir.path());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("its spp was 8, this command's is 4"), std::string::npos) << r.output;
  r = runWith(withPath(bin), farm + " --seed 3 --resume --dry-run", dir.path());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("'--seed' '0'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("'--seed' '3'"), std::string::npos) << r.output;
  // The same render spelled with its defaults (the seed, the depth, the scene file's spp) is
  // the same render: it was refused for its text.
  r = runWith(withPath(bin), farm + " --seed 0 --max-depth 16 --spp 8 --resume --dry-run",
              dir.path());
  EXPECT_EQ(r.code, 0) << r.output;

  // Parts 0 and 3 rendered (by hand, as the tasks would), then --resume submits 1 and 2.
  for (auto [i, part] : {std::pair{0, "--tile 0/2 --samples 0:4"}, {3, "--tile 1/2 --samples 4:8"}})
    ASSERT_EQ(
        run(fmt::format("render room.toml -q -o out.exr.farm/parts/part-{:04}.exr {}", i, part),
            dir.path())
            .code,
        0);
  r = run("farm status out.exr.farm", dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("2/4 parts complete"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" 50.0%"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("merge: job 102"), std::string::npos) << r.output;
  EXPECT_TRUE(
      std::regex_search(r.output, std::regex(R"(\n +0 +\[0,32\)x\[0,12\) +0:4 +101_0 .* 100%)")))
      << r.output;
  r = runWith(withPath(bin), farm + " --resume --dry-run", dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("#SBATCH --array=1-2\n"), std::string::npos) << r.output;
  r = runWith(withPath(bin), farm + " --resume", dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("parts job 103 (array 1-2: 2 of 4 parts)"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("merge job 104 (afterok:103)"), std::string::npos) << r.output;
  EXPECT_NE(readFile(work / "scripts/parts-2.sbatch").find("#SBATCH --array=1-2\n"),
            std::string::npos);

  // Every part complete: only the merge goes, with nothing to wait for.
  for (auto [i, part] : {std::pair{1, "--tile 0/2 --samples 4:8"}, {2, "--tile 1/2 --samples 0:4"}})
    ASSERT_EQ(
        run(fmt::format("render room.toml -q -o out.exr.farm/parts/part-{:04}.exr {}", i, part),
            dir.path())
            .code,
        0);
  r = runWith(withPath(bin), farm + " --resume", dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("parts job"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("merge job 105\n"), std::string::npos) << r.output;
  // And once merged, nothing at all.
  ASSERT_EQ(run("merge out.exr.farm/parts/part-0000.exr out.exr.farm/parts/part-0001.exr "
                "out.exr.farm/parts/part-0002.exr out.exr.farm/parts/part-0003.exr -o out.exr -q",
                dir.path())
                .code,
            0);
  r = runWith(withPath(bin), farm + " --resume", dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("nothing to submit"), std::string::npos) << r.output;
}

TEST(FarmCli, MergedMetadataListsEachPartsHostAndJob) {
  TempDir dir;
  writeScene(dir);
  ASSERT_EQ(run("render room.toml -q -o a.exr --tile 0/2 --job-id 55_0", dir.path()).code, 0);
  ASSERT_EQ(run("render room.toml -q -o b.exr --tile 1/2 --job-id 55_1", dir.path()).code, 0);
  ASSERT_EQ(run("merge a.exr b.exr -o m.exr -q --job-id 56", dir.path()).code, 0);
  std::map<std::string, std::string> meta;
  ASSERT_EQ(readExrMetadata(dir.path() / "m.exr", meta), "");
  EXPECT_EQ(meta["illum/jobId"], "56");
  EXPECT_FALSE(meta["illum/host"].empty());
  const std::string host = meta["illum/host"];
  const std::string& parts = meta["illum/parts"];
  EXPECT_NE(parts.find("a.exr region=0,0,32,12 samples=0:8 host=" + host + " job=55_0"),
            std::string::npos)
      << parts;
  EXPECT_NE(parts.find("\nb.exr region=0,12,32,24 samples=0:8 host=" + host + " job=55_1"),
            std::string::npos)
      << parts;
  // A part's own EXR names its job and host.
  ASSERT_EQ(readExrMetadata(dir.path() / "a.exr", meta), "");
  EXPECT_EQ(meta["illum/jobId"], "55_0");
  EXPECT_EQ(meta["illum/host"], host);
  // Parts write no preview with --no-preview, even when the scene names one.
  dir.write("p.toml", readFile(dir.path() / "room.toml") + "[output]\npreview = \"p.png\"\n");
  ASSERT_EQ(run("render p.toml -q -o c.exr --tile 0/2 --no-preview", dir.path()).code, 0);
  EXPECT_FALSE(fs::exists(dir.path() / "c.png"));
  EXPECT_EQ(run("render p.toml -q -o c.exr --preview x.png --no-preview", dir.path()).code, 1);
}

}  // namespace
}  // namespace illum
