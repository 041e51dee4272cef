// The farm's split and its batch scripts (app/farm_plan.h, app/farm_scripts.h): parts cover
// every pixel and sample once, the #SBATCH lines say what sbatch must do, and the scripts,
// run by bash as Slurm would, hand illum exactly the paths and arguments given (spaces,
// quotes, $, #, %, backslashes and all).
#include "app/farm_scripts.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include "app/farm_plan.h"
#include "app/shell_quote.h"
#include "temp_dir.h"

namespace illum {
namespace {

namespace fs = std::filesystem;

using testing::TempDir;

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// sbatch's reading of an #SBATCH line's arguments (src/sbatch/opt.c, _get_argument): words
// split at blanks, '...' and "..." group, a backslash takes the next character as it is, an
// unquoted # starts a comment.
std::vector<std::string> sbatchWords(const std::string& line) {
  std::vector<std::string> words;
  std::string w;
  bool in = false, escape = false;
  char quote = 0;
  for (char c : line.substr(std::string("#SBATCH").size())) {
    if (escape) {
      w += c;
      escape = false;
      in = true;
    } else if (c == '\\') {
      escape = true;
    } else if (quote) {
      if (c == quote)
        quote = 0;
      else
        w += c;
    } else if (c == '"' || c == '\'') {
      quote = c;
      in = true;
    } else if (c == '#') {
      break;
    } else if (c == ' ' || c == '\t') {
      if (in) words.push_back(w);
      w.clear();
      in = false;
    } else {
      w += c;
      in = true;
    }
  }
  if (in) words.push_back(w);
  return words;
}

// Every #SBATCH option of a script, as sbatch reads them.
std::vector<std::string> directives(const std::string& script) {
  std::vector<std::string> out;
  for (const std::string& l : lines(script))
    if (l.rfind("#SBATCH", 0) == 0)
      for (const std::string& w : sbatchWords(l)) out.push_back(w);
  return out;
}

bool has(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

FarmPlan examplePlan(const fs::path& root) {
  FarmPlan plan;
  plan.scene = root / "scene dir/it's \"my\" $HOME #1 50%.toml";
  plan.output = root / "out dir/frame 'final' $x.exr";
  plan.workDir = root / "work dir/it's \"a\" $USER #2 100%";
  plan.cwd = root / "cwd 'q'";
  plan.illum = root / "bin dir/fake illum";
  plan.tiles = 2;
  plan.chunks = 2;
  plan.spp = 16;
  plan.width = 64;
  plan.height = 48;
  plan.renderArgs = {"--set", "render.max_depth=3", "--search-path", "tex 'dir' \\ $PATH `x`"};
  plan.mergeArgs = {"--half"};
  plan.writeEvery = 5;
  plan.textureCache = "/local/scratch/illum tx";
  plan.sbatch.partition = "gpu part";
  plan.sbatch.account = "acct";
  plan.sbatch.time = "1:00:00";
  plan.sbatch.mem = "4G";
  plan.sbatch.cpusPerTask = 3;
  plan.sbatch.extra = {"--qos=high \"x\"", "--constraint=a|b"};
  EXPECT_EQ(makeParts(plan), "");
  return plan;
}

TEST(FarmPlan, PartsCoverEveryPixelAndSampleOnce) {
  FarmPlan plan;
  plan.width = 37;
  plan.height = 23;
  plan.spp = 10;
  plan.tiles = 6;
  plan.chunks = 3;
  ASSERT_EQ(makeParts(plan), "");
  ASSERT_EQ(plan.parts.size(), 18u);
  std::vector<int> covered(37 * 23, 0);
  for (size_t i = 0; i < plan.parts.size(); ++i) {
    const FarmPart& p = plan.parts[i];
    EXPECT_EQ(p.index, int(i));
    EXPECT_EQ(p.tile, std::to_string(i / 3) + "/6");
    EXPECT_EQ(p.file, fmt::format("part-{:04}.exr", i));
    for (int y = p.region.y0; y < p.region.y1; ++y)
      for (int x = p.region.x0; x < p.region.x1; ++x)
        covered[size_t(y * 37 + x)] += int(p.sampleEnd - p.sampleBegin);
  }
  for (int c : covered) ASSERT_EQ(c, 10);
  // Chunks: floor(c * spp / n).
  EXPECT_EQ(plan.parts[0].sampleBegin, 0u);
  EXPECT_EQ(plan.parts[0].sampleEnd, 3u);
  EXPECT_EQ(plan.parts[1].sampleEnd, 6u);
  EXPECT_EQ(plan.parts[2].sampleEnd, 10u);

  plan.tiles = 1;
  plan.chunks = 1;
  ASSERT_EQ(makeParts(plan), "");
  ASSERT_EQ(plan.parts.size(), 1u);
  EXPECT_EQ(plan.parts[0].tile, "");
  EXPECT_EQ(plan.parts[0].region, (PixelRegion{0, 0, 37, 23}));

  plan.chunks = 11;
  EXPECT_NE(makeParts(plan), "") << "more chunks than samples";
  plan.chunks = 1;
  plan.tiles = 9999;
  EXPECT_NE(makeParts(plan), "") << "more tiles than pixels";
}

TEST(FarmPlan, ArraySpecsAreRanges) {
  EXPECT_EQ(arraySpec({0, 1, 2, 3}), "0-3");
  EXPECT_EQ(arraySpec({1, 3, 4, 5, 9}), "1,3-5,9");
  EXPECT_EQ(arraySpec({7}), "7");
}

TEST(FarmPlan, PlanFileRoundTripsAndNamesTheFirstDifference) {
  TempDir dir;
  FarmPlan plan = examplePlan(dir.path());
  plan.workDir = dir.path();
  ASSERT_EQ(writePlanFile(plan), "");
  ASSERT_EQ(appendSubmission(plan, {"12", "13", {0, 1, 2, 3}, "t1"}), "");
  ASSERT_EQ(appendSubmission(plan, {"", "20", {}, "t2"}), "");
  StoredFarm stored;
  ASSERT_EQ(readPlanFile(dir.path(), stored), "");
  EXPECT_EQ(planMismatch(stored, plan), "");
  ASSERT_EQ(stored.submissions.size(), 2u);
  EXPECT_EQ(stored.submissions[0].arrayJob, "12");
  EXPECT_EQ(stored.submissions[0].parts, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(stored.submissions[1].arrayJob, "");
  EXPECT_EQ(stored.submissions[1].mergeJob, "20");
  FarmPlan back;
  ASSERT_EQ(planFromStored(dir.path(), stored, back), "");
  EXPECT_EQ(back.scene, plan.scene);
  EXPECT_EQ(back.output, plan.output);
  EXPECT_EQ(back.parts.size(), 4u);

  FarmPlan other = plan;
  other.spp = 32;
  EXPECT_NE(planMismatch(stored, other).find("spp"), std::string::npos);
  other = plan;
  other.renderArgs.push_back("--aov");
  EXPECT_NE(planMismatch(stored, other).find("render"), std::string::npos);
  EXPECT_NE(readPlanFile(dir.path() / "nowhere", stored), "");
}

TEST(FarmScripts, PartsScriptDirectivesAreWhatSbatchNeeds) {
  const FarmPlan plan = examplePlan("/shared");
  const std::string script = partsScript(plan, {0, 1, 2, 3});
  EXPECT_EQ(script.rfind("#!/bin/bash\n", 0), 0u);
  const auto d = directives(script);
  EXPECT_TRUE(has(d, "--array=0-3"));
  EXPECT_TRUE(has(d, "--requeue"));
  EXPECT_TRUE(has(d, "--open-mode=append"));
  EXPECT_TRUE(has(d, "--partition=gpu part"));
  EXPECT_TRUE(has(d, "--account=acct"));
  EXPECT_TRUE(has(d, "--time=1:00:00"));
  EXPECT_TRUE(has(d, "--mem=4G"));
  EXPECT_TRUE(has(d, "--cpus-per-task=3"));
  EXPECT_TRUE(has(d, "--qos=high \"x\""));
  EXPECT_TRUE(has(d, "--constraint=a|b"));
  EXPECT_TRUE(has(d, "--chdir=" + plan.cwd.string()));
  // The log pattern: the work dir literally (% doubled), the task id through %4a.
  EXPECT_TRUE(has(d, "--output=/shared/work dir/it's \"a\" $USER #2 100%%/logs/part-%4a.log"));
  EXPECT_TRUE(has(d, "--job-name=illum-frame 'final' $x"));
  // Only some parts: their indices.
  EXPECT_TRUE(has(directives(partsScript(plan, {1, 3})), "--array=1,3"));
  // No #SBATCH after the first command (sbatch stops reading them there).
  bool command = false;
  for (const std::string& l : lines(script)) {
    if (l.rfind("#SBATCH", 0) == 0) {
      EXPECT_FALSE(command) << l;
    }
    if (!l.empty() && l[0] != '#') command = true;
  }
}

TEST(FarmScripts, MergeScriptDirectives) {
  const FarmPlan plan = examplePlan("/shared");
  const auto d = directives(mergeScript(plan));
  EXPECT_FALSE(has(d, "--requeue"));
  EXPECT_TRUE(has(d, "--job-name=illum-frame 'final' $x-merge"));
  EXPECT_TRUE(has(d, "--output=/shared/work dir/it's \"a\" $USER #2 100%%/logs/merge.log"));
  EXPECT_TRUE(has(d, "--partition=gpu part"));
  for (const std::string& w : d) EXPECT_EQ(w.find("--array"), std::string::npos);
  const auto c = sbatchMergeCommand("/w/merge-1.sbatch", "12");
  EXPECT_TRUE(has(c, "--dependency=afterok:12"));
  EXPECT_TRUE(has(c, "--kill-on-invalid-dep=no"));
  EXPECT_TRUE(has(c, "--parsable"));
  EXPECT_FALSE(has(sbatchMergeCommand("/w/m", ""), "--kill-on-invalid-dep=no"));
}

// Runs `script` with bash as Slurm would (task `task` of job 77), with plan.illum a fake that
// writes each argument it got on a line of its own, and returns those lines.
std::vector<std::string> argumentsOf(const TempDir& dir, const FarmPlan& plan,
                                     const std::string& script, int task) {
  fs::create_directories(plan.illum.parent_path());
  const fs::path record = dir.path() / "args.txt";
  {
    std::ofstream fake(plan.illum);
    fake << "#!/bin/bash\nfor a in \"$@\"; do printf '%s\\n' \"$a\"; done > " +
                shellQuote(record.string()) +
                "\nprintf 'ILLUM_TEXTURE_CACHE=%s\\n' \"${ILLUM_TEXTURE_CACHE-unset}\" >> " +
                shellQuote(record.string()) + "\n";
  }
  ::chmod(plan.illum.c_str(), 0755);
  const fs::path file = dir.path() / "job.sbatch";
  std::ofstream(file) << script;
  const std::string cmd = "env SLURM_ARRAY_TASK_ID=" + std::to_string(task) +
                          " SLURM_ARRAY_JOB_ID=77 SLURM_JOB_ID=78 SLURM_CPUS_PER_TASK=3 bash " +
                          shellQuote(file.string()) + " 2>/dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << script;
  return lines(readFile(record));
}

TEST(FarmScripts, TasksGetExactlyTheirPartsArguments) {
  TempDir dir;
  const FarmPlan plan = examplePlan(dir.path());
  const auto args = argumentsOf(dir, plan, partsScript(plan, {0, 1, 2, 3}), 2);
  const std::vector<std::string> want = {"render",
                                         plan.scene.string(),
                                         "-o",
                                         (plan.workDir / "parts/part-0002.exr").string(),
                                         "--tile",
                                         "1/2",
                                         "--samples",
                                         "0:8",
                                         "--resume",
                                         "--no-preview",
                                         "--write-every",
                                         "5",
                                         "--progress",
                                         "lines",
                                         "--threads",
                                         "3",
                                         "--job-id",
                                         "77_2",
                                         "--set",
                                         "render.max_depth=3",
                                         "--search-path",
                                         "tex 'dir' \\ $PATH `x`",
                                         "ILLUM_TEXTURE_CACHE=/local/scratch/illum tx"};
  EXPECT_EQ(args, want);
  // A task id outside the plan fails instead of rendering something else.
  const fs::path file = dir.path() / "bad.sbatch";
  std::ofstream(file) << partsScript(plan, {0, 1});
  const std::string cmd =
      "env SLURM_ARRAY_TASK_ID=3 bash " + shellQuote(file.string()) + " >/dev/null 2>&1";
  EXPECT_NE(std::system(cmd.c_str()), 0);
}

TEST(FarmScripts, MergeGetsEveryPartAndTheOutput) {
  TempDir dir;
  const FarmPlan plan = examplePlan(dir.path());
  auto args = argumentsOf(dir, plan, mergeScript(plan), 0);
  ASSERT_EQ(args.size(), 1 + 4 + 5 + 1u);
  EXPECT_EQ(args[0], "merge");
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(args[size_t(1 + i)],
              (plan.workDir / fmt::format("parts/part-{:04}.exr", i)).string());
  EXPECT_EQ(args[5], "-o");
  EXPECT_EQ(args[6], plan.output.string());
  EXPECT_EQ(args[7], "--job-id");
  EXPECT_EQ(args[8], "78");
  EXPECT_EQ(args[9], "--half");
}

TEST(FarmScripts, QuotingRoundTrips) {
  for (const std::string s : {"", "plain", "a b", "it's", "\"q\"", "$HOME `id` $(id)", "a\\b", "#x",
                              "100%", "tab\there", "'", "''"}) {
    const std::string cmd = "printf '%s' " + shellQuote(s);
    FILE* p = popen(cmd.c_str(), "r");
    ASSERT_TRUE(p);
    std::string got;
    char buf[256];
    for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) got.append(buf, n);
    pclose(p);
    EXPECT_EQ(got, s);
    const auto words = sbatchWords("#SBATCH " + sbatchQuote(s));
    ASSERT_EQ(words.size(), 1u) << s;
    EXPECT_EQ(words[0], s);
  }
  EXPECT_EQ(sbatchFilePattern("/a/100%/b"), "/a/100%%/b");
}

}  // namespace
}  // namespace illum
