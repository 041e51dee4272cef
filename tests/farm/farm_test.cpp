// `illum farm slurm` against a real Slurm cluster (ctest label `farm`; README, Rendering on a
// cluster): tiles and sample chunks merge into the single-machine image bit for bit, a task
// cancelled mid-render and requeued (and one requeued while running, as a preemption does)
// resumes from its checkpoint to the same bits, and --resume submits only missing parts.
//
// The cluster is $SLURM_CONF's, else the one `tools/slurm-local.sh start` runs for this
// checkout. Without a cluster that answers, every test here is skipped, saying why.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "app/shell_quote.h"
#include "app/slurm.h"
#include "app/subprocess.h"
#include "cli_support.h"
#include "film/exr_io.h"
#include "test_scene.h"

namespace illum {
namespace {

namespace fs = std::filesystem;
using namespace cli_support;
using testing::TempDir;

// "" when a Slurm cluster answers (SLURM_CONF set for the children), else why not.
std::string clusterProblem() {
  static const std::string problem = [] {
    if (!std::getenv("SLURM_CONF")) {
      const ProcessResult env =
          runProcess({"bash", std::string(ILLUM_SOURCE_DIR) + "/tools/slurm-local.sh", "env"});
      std::smatch m;
      if (env.exitCode == 0 && std::regex_search(env.out, m, std::regex("SLURM_CONF='([^']+)'")))
        ::setenv("SLURM_CONF", m[1].str().c_str(), 1);
    }
    if (!programAvailable("sbatch"))
      return std::string("no Slurm client commands (sbatch) in PATH");
    const ProcessResult ping = runProcess({"scontrol", "ping"});
    if (ping.exitCode != 0 || ping.out.find("is UP") == std::string::npos)
      return fmt::format(
          "no Slurm controller answers (SLURM_CONF={}): start one with `bash "
          "tools/slurm-local.sh start` ({})",
          std::getenv("SLURM_CONF") ? std::getenv("SLURM_CONF") : "unset",
          ping.err.empty() ? ping.out : ping.err);
    const ProcessResult nodes = runProcess({"sinfo", "-h", "-o", "%T"});
    if (nodes.out.find("idle") == std::string::npos &&
        nodes.out.find("mixed") == std::string::npos &&
        nodes.out.find("alloc") == std::string::npos)
      return "the Slurm cluster has no usable node: " + nodes.out;
    ::setenv("ILLUM_FARM_POLL_SECONDS", "0.3", 1);
    return std::string();
  }();
  return problem;
}

#define REQUIRE_CLUSTER()                               \
  do {                                                  \
    if (std::string p = clusterProblem(); !p.empty()) { \
      GTEST_SKIP() << "Slurm farm test skipped: " << p; \
    }                                                   \
  } while (0)

void writeRoom(const fs::path& dir) {
  fs::create_directories(dir);
  std::ofstream(dir / "room.mtl") << "newmtl wall\nKd 0.7 0.7 0.7\nnewmtl red\nKd 0.7 0.1 0.1\n"
                                     "newmtl lamp\nKd 0 0 0\nKe 20 20 20\n";
  std::ofstream(dir / "room.obj")
      << "mtllib room.mtl\nv -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\n"
         "v 1 1 1\nv -1 1 1\nv -0.3 0.99 -0.3\nv 0.3 0.99 -0.3\nv 0.3 0.99 0.3\n"
         "v -0.3 0.99 0.3\no room\nusemtl wall\nf 1 2 3 4\nf 1 5 6 2\nf 4 3 7 8\nf 2 6 7 3\n"
         "o leftwall\nusemtl red\nf 1 4 8 5\no lamp\nusemtl lamp\nf 9 10 11 12\n";
  std::ofstream(dir / "room.toml")
      << "obj = \"room.obj\"\n[camera]\nfrom = [0, 0, 3.2]\nto = [0, 0, 0]\nfov = 45\n"
         "[render]\nwidth = 48\nheight = 40\nspp = 32\n";
}

ExrContents contents(const fs::path& p) {
  ExrContents c;
  EXPECT_EQ(readExrContents(p, c), "") << p;
  return c;
}

void expectIdentical(const fs::path& a, const fs::path& b) {
  const ExrContents x = contents(a), y = contents(b);
  EXPECT_EQ(x.dataWindow, y.dataWindow);
  EXPECT_TRUE(x.rgba.pixels == y.rgba.pixels) << a << " vs " << b;
  ASSERT_EQ(x.planes.size(), y.planes.size());
  for (size_t i = 0; i < x.planes.size(); ++i)
    EXPECT_TRUE(x.planes[i].values == y.planes[i].values) << x.planes[i].name;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int waitFor(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

using Clock = std::chrono::steady_clock;

// Polls `ready` every 0.1 s for at most `seconds`.
template <typename F>
bool eventually(double seconds, F ready) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return ready();
}

std::string stateOf(const std::string& job) {
  const auto jobs = slurmJobs({job.substr(0, job.find('_'))});
  auto it = jobs.find(job);
  return it == jobs.end() ? "" : it->second.state;
}

// The parts job of a farm's latest submission, from its plan file.
std::string partsJob(const fs::path& work) {
  const std::string plan = readFile(work / "farm.plan");
  const std::regex submission("submission=(\\S+) ");
  std::string last;
  for (auto it = std::sregex_iterator(plan.begin(), plan.end(), submission);
       it != std::sregex_iterator(); ++it)
    last = (*it)[1];
  return last == "-" ? std::string() : last;
}

// A folder name no batch script may mangle.
const char* kHostile = "farm it's \"a\" $HOME #1 50% dir";

TEST(Farm, FourTilesMergeIntoTheSingleRenderBitForBitAndResumeSubmitsOnlyTheMissingPart) {
  REQUIRE_CLUSTER();
  TempDir dir;
  const fs::path root = dir.path() / kHostile;
  writeRoom(root / "scene dir");
  const fs::path scene = root / "scene dir/room.toml";
  const fs::path out = root / "out/tiles.exr";
  const auto t0 = Clock::now();
  CommandResult r = run(fmt::format("farm slurm {} -o {} --tiles 4 --aov albedo,depth --wait",
                                    shellQuote(scene.string()), shellQuote(out.string())),
                        dir.path());
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  ASSERT_EQ(r.code, 0) << r.output;
  std::cerr << fmt::format("[farm] 4 tiles submitted, rendered and merged in {:.1f} s\n", seconds);
  EXPECT_TRUE(std::regex_search(r.output, std::regex("parts job \\d+ \\(array 0-3: 4 of 4")))
      << r.output;
  ASSERT_EQ(
      run(fmt::format("render {} -q -o single.exr --aov albedo,depth", shellQuote(scene.string())),
          dir.path())
          .code,
      0);
  expectIdentical(dir.path() / "single.exr", out);

  // The metadata names every part, its job and host.
  std::map<std::string, std::string> meta;
  ASSERT_EQ(readExrMetadata(out, meta), "");
  const std::string job = partsJob(out.string() + ".farm");
  for (int k = 0; k < 4; ++k)
    EXPECT_NE(meta["illum/parts"].find(fmt::format("part-{:04}.exr region=", k)),
              std::string::npos);
  EXPECT_NE(meta["illum/parts"].find("job=" + job + "_3"), std::string::npos)
      << meta["illum/parts"];
  EXPECT_EQ(meta["illum/parts"].find("host=-"), std::string::npos) << meta["illum/parts"];
  EXPECT_FALSE(meta["illum/jobId"].empty());

  const fs::path work = out.string() + ".farm";
  // sbatch read the quoted #SBATCH paths as they are (logs where the scripts say).
  for (const char* log : {"logs/part-0000.log", "logs/part-0003.log", "logs/merge.log"})
    EXPECT_TRUE(fs::exists(work / log)) << log;
  EXPECT_NE(readFile(work / "logs/merge.log").find("merged 4 part(s)"), std::string::npos);
  r = run("farm status " + shellQuote(work.string()), dir.path());
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.output.find("4/4 parts complete"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("100.0%"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(job + "_2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("COMPLETED"), std::string::npos) << r.output;

  // One part lost (and the merged image): --resume renders that one part and merges again.
  fs::remove(work / "parts/part-0002.exr");
  fs::remove(work / "parts/part-0002.exr.checkpoint");
  fs::remove(out);
  r = run(fmt::format("farm slurm {} -o {} --tiles 4 --aov albedo,depth --wait --resume",
                      shellQuote(scene.string()), shellQuote(out.string())),
          dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex("parts job \\d+ \\(array 2: 1 of 4")))
      << r.output;
  expectIdentical(dir.path() / "single.exr", out);
}

TEST(Farm, FourSampleChunksMergeIntoTheSingleRenderBitForBit) {
  REQUIRE_CLUSTER();
  TempDir dir;
  writeRoom(dir.path());
  const auto t0 = Clock::now();
  CommandResult r =
      run("farm slurm room.toml -o chunks.exr --sample-chunks 4 --aov variance --wait", dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  std::cerr << fmt::format("[farm] 4 sample chunks submitted, rendered and merged in {:.1f} s\n",
                           std::chrono::duration<double>(Clock::now() - t0).count());
  ASSERT_EQ(run("render room.toml -q -o single.exr --aov variance", dir.path()).code, 0);
  expectIdentical(dir.path() / "single.exr", dir.path() / "chunks.exr");
}

TEST(Farm, AFailedPartIsNamedByWaitAndResumeRendersItAlone) {
  REQUIRE_CLUSTER();
  TempDir dir;
  writeRoom(dir.path());
  // Part 2 finds a damaged checkpoint, which its `render --resume` refuses (exit 2).
  dir.write("fail.exr.farm/parts/part-0002.exr.checkpoint", "not a checkpoint\n");
  const std::string farm = "farm slurm room.toml -o fail.exr --tiles 2 --sample-chunks 2 --wait";
  CommandResult r = run(farm, dir.path());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("parts 2 failed"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.path() / "fail.exr"));
  r = run("farm status fail.exr.farm", dir.path());
  EXPECT_NE(r.output.find("FAILED"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("3/4 parts complete"), std::string::npos) << r.output;
  const std::string firstMerge = [&] {
    std::smatch m;
    const std::string plan = readFile(dir.path() / "fail.exr.farm/farm.plan");
    return std::regex_search(plan, m, std::regex("submission=\\S+ (\\S+) ")) ? m[1].str() : "";
  }();

  // Repaired, --resume renders part 2 alone; the merge left waiting on the failed array goes.
  fs::remove(dir.path() / "fail.exr.farm/parts/part-0002.exr.checkpoint");
  r = run(farm + " --resume", dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex("parts job \\d+ \\(array 2: 1 of 4")))
      << r.output;
  EXPECT_NE(r.output.find("cancelled the earlier merge job " + firstMerge), std::string::npos)
      << r.output;
  ASSERT_EQ(run("render room.toml -q -o single.exr", dir.path()).code, 0);
  expectIdentical(dir.path() / "single.exr", dir.path() / "fail.exr");
}

TEST(Farm, TasksCancelledOrRequeuedMidRenderResumeFromTheirCheckpointsToTheSameBits) {
  REQUIRE_CLUSTER();
  TempDir dir;
  writeRoom(dir.path());
  // About 2.5 s per part on one CPU, rewriting its EXR and checkpoint four times a second.
  const std::string options = "--tiles 4 --res 80x60 --spp 3072 --write-every 0.25";
  const auto t0 = Clock::now();
  auto since = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  const pid_t farm =
      spawnIllum(dir.path(), "farm", "slurm", "room.toml", "-o", "requeue.exr", "--tiles", "4",
                 "--res", "80x60", "--spp", "3072", "--write-every", "0.25", "--wait");
  const fs::path work = dir.path() / "requeue.exr.farm";
  std::string job;
  ASSERT_TRUE(eventually(20, [&] { return !(job = partsJob(work)).empty(); }));
  const std::string a = job + "_0", b = job + "_1";
  // Both first tasks running, each with some of its samples written.
  auto samplesIn = [&](int part) {
    std::map<std::string, std::string> meta;
    if (!readExrMetadata(work / fmt::format("parts/part-{:04}.exr", part), meta).empty()) return 0L;
    return std::atol(meta["illum/samplesTotal"].c_str());
  };
  ASSERT_TRUE(eventually(30,
                         [&] {
                           return stateOf(a) == "RUNNING" && stateOf(b) == "RUNNING" &&
                                  samplesIn(0) > 0 && samplesIn(1) > 0;
                         }))
      << stateOf(a) << " " << stateOf(b);
  // Task 1 cancelled, as a user or an administrator would; task 0 requeued while it runs, as
  // a preemption does. Each gets SIGTERM and keeps what it rendered.
  const double running = since();
  ASSERT_EQ(runProcess({"scancel", b}).exitCode, 0);
  ASSERT_EQ(runProcess({"scontrol", "requeue", a}).exitCode, 0);
  ASSERT_TRUE(eventually(20, [&] { return stateOf(b) == "CANCELLED"; })) << stateOf(b);
  const long kept = samplesIn(1);
  EXPECT_GT(kept, 0);
  EXPECT_LT(kept, 20L * 15 * 3072) << "cancelled mid-render";
  EXPECT_TRUE(fs::exists(work / "parts/part-0001.exr.checkpoint"));
  ASSERT_EQ(runProcess({"scontrol", "requeue", b}).exitCode, 0);

  EXPECT_EQ(waitFor(farm), 0);
  const double merged = since();
  for (const char* log : {"logs/part-0000.log", "logs/part-0001.log"}) {
    const std::string text = readFile(work / log);
    EXPECT_NE(text.find("interrupted by SIGTERM"), std::string::npos) << log << "\n" << text;
    EXPECT_NE(text.find("restart 1"), std::string::npos) << log << "\n" << text;
    EXPECT_NE(text.find("resuming from"), std::string::npos) << log << "\n" << text;
  }
  ASSERT_EQ(
      run("render room.toml -q -o single.exr " + options.substr(options.find("--res")), dir.path())
          .code,
      0);
  std::cerr << fmt::format(
      "[farm] requeue: tasks 0 and 1 running at {:.1f} s, merged at {:.1f} s, single render "
      "done at {:.1f} s\n",
      running, merged, since());
  expectIdentical(dir.path() / "single.exr", dir.path() / "requeue.exr");
}

}  // namespace
}  // namespace illum
