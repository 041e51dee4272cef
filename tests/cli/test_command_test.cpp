// `illum test` as a user runs it on a folder of golden cases: exit codes, the summary, --update
// (notes with default tolerances and the real spp), --filter, --jobs, JUnit (parsed with expat)
// and the HTML report, loaded in headless Chromium.
#include <expat.h>
#include <gtest/gtest.h>

#include <array>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "cli_support.h"
#include "film/exr_io.h"
#include "test_scene.h"

namespace illum {
namespace {

using cli_support::run;
using testing::TempDir;
namespace fs = std::filesystem;

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A case folder: a grey plane and a coloured box under a sky, small and quick.
void writeCase(const TempDir& dir, const std::string& name, const std::string& kd) {
  const std::string base = "suite/" + name + "/" + name;
  dir.write(base + ".mtl", "newmtl floor\nKd 0.5 0.5 0.5\nnewmtl paint\nKd " + kd + "\n");
  dir.write(base + ".obj",
            "mtllib " + name +
                ".mtl\nusemtl floor\nv -2 0 -2\nv 2 0 -2\nv 2 0 2\nv -2 0 2\nf 1 4 3 2\n"
                "usemtl paint\nv -0.5 0 0.5\nv 0.5 0 0.5\nv 0.5 1 0.5\nv -0.5 1 0.5\n"
                "v -0.5 0 -0.5\nv 0.5 0 -0.5\nv 0.5 1 -0.5\nv -0.5 1 -0.5\n"
                "f 5 6 7 8\nf 6 10 11 7\nf 8 7 11 12\nf 9 5 8 12\n");
  dir.write(base + ".toml", "obj = \"" + name +
                                ".obj\"\n[camera]\nfrom = [2.0, 2.0, 3.0]\nto = [0.0, 0.4, 0.0]\n"
                                "fov = 40.0\n[render]\nwidth = 24\nheight = 16\nspp = 4\n"
                                "[environment]\ncolor = [0.8, 0.8, 0.8]\n");
}

struct Junit {
  int suites = 0, cases = 0;
  std::map<std::string, std::string> verdict;  // testcase name -> "pass", "failure", "error"
  std::string current;
};

void XMLCALL startElement(void* data, const XML_Char* name, const XML_Char** attrs) {
  auto* j = static_cast<Junit*>(data);
  const std::string n = name;
  if (n == "testsuite") ++j->suites;
  if (n == "testcase") {
    ++j->cases;
    for (int i = 0; attrs[i]; i += 2)
      if (std::string(attrs[i]) == "name") j->current = attrs[i + 1];
    j->verdict[j->current] = "pass";
  }
  if (n == "failure" || n == "error") j->verdict[j->current] = n;
}
void XMLCALL endElement(void*, const XML_Char*) {}

Junit parseJunit(const fs::path& file) {
  const std::string xml = readText(file);
  Junit j;
  XML_Parser parser = XML_ParserCreate("UTF-8");
  XML_SetUserData(parser, &j);
  XML_SetElementHandler(parser, startElement, endElement);
  EXPECT_EQ(XML_Parse(parser, xml.data(), int(xml.size()), 1), XML_STATUS_OK)
      << XML_ErrorString(XML_GetErrorCode(parser)) << "\n"
      << xml;
  XML_ParserFree(parser);
  return j;
}

TEST(TestCommand, AnMtlEditFailsItsCaseAndUpdateMakesBothPass) {
  TempDir dir;
  writeCase(dir, "box", "0.8 0.2 0.1");
  writeCase(dir, "plane", "0.1 0.3 0.8");
  // No references and notes yet: each case is an error, and says how to make them.
  auto r = run("test suite", dir.path());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("has no note box.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("2 cases: 0 passed, 0 warned, 0 failed, 2 could not run"),
            std::string::npos)
      << r.output;

  r = run("test suite --update", dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("2 references updated"), std::string::npos) << r.output;
  // The note: default tolerances, the command, version, seed and the real spp.
  const std::string note = readText(dir.path() / "suite/box/box.json");
  for (const char* key : {"\"compare\"", "\"failrelative\": 0.01", "\"regions\": 0.005",
                          "\"spp\": 4", "\"seed\": 0", "\"illum\": ",
                          "\"command\": \"illum render "
                          "box.toml -o box.exr\"",
                          "\"warnings\": []"})
    EXPECT_NE(note.find(key), std::string::npos) << key << "\n" << note;
  ExrContents exr;
  ASSERT_EQ(readExrContents(dir.path() / "suite/box/box.exr", exr), "");
  EXPECT_EQ(exr.samplesPerPixel, 4);
  EXPECT_EQ(exr.metadata["illum/spp"], "4");

  r = run("test suite --junit out.xml", dir.path());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("2 cases: 2 passed, 0 warned, 0 failed, 0 could not run"),
            std::string::npos)
      << r.output;

  // 0.2 -> 0.25 in one channel of one material: that case fails, the other still passes.
  writeCase(dir, "box", "0.8 0.25 0.1");
  r = run("test suite --jobs 2 --junit out.xml", dir.path());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("2 cases: 1 passed, 0 warned, 1 failed, 0 could not run (2 jobs"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("FAILURE box:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("region 'paint'"), std::string::npos) << r.output;
  Junit j = parseJunit(dir.path() / "out.xml");
  EXPECT_EQ(j.suites, 1);
  EXPECT_EQ(j.cases, 2);
  EXPECT_EQ(j.verdict["box"], "failure");
  EXPECT_EQ(j.verdict["plane"], "pass");

  // --filter narrows; a bad expression is a usage error.
  r = run("test suite --filter '^pla'", dir.path());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("1 cases: 1 passed"), std::string::npos) << r.output;
  EXPECT_EQ(run("test suite --filter '('", dir.path()).code, 1);
  EXPECT_EQ(run("test suite --filter nothing", dir.path()).code, 2);

  r = run("test suite --update", dir.path());
  EXPECT_EQ(r.code, 0) << r.output;
  r = run("test suite --junit out.xml", dir.path());
  EXPECT_EQ(r.code, 0) << r.output;
  j = parseJunit(dir.path() / "out.xml");
  EXPECT_EQ(j.verdict["box"], "pass");
  EXPECT_EQ(j.verdict["plane"], "pass");

  // A new warning fails the case (the notes list none).
  dir.write("suite/plane/plane.mtl",
            "newmtl floor\nKd 0.5 0.5 0.5\nbogus 1\nnewmtl paint\nKd "
            "0.1 0.3 0.8\n");
  r = run("test suite", dir.path());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("new warning: plane.mtl:3"), std::string::npos) << r.output;

  // A note's bound that would pass every image is refused: the case cannot run.
  const std::string boxNote = readText(dir.path() / "suite/box/box.json");
  const std::string given = "\"failpercent\": 0.02";
  const size_t at = boxNote.find(given);
  ASSERT_NE(at, std::string::npos) << boxNote;
  const std::string edited =
      boxNote.substr(0, at) + "\"failpercent\": 150" + boxNote.substr(at + given.size());
  dir.write("suite/box/box.json", edited);
  r = run("test suite --filter box", dir.path());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("compare.failpercent must be in [0, 100], not 150"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("1 could not run"), std::string::npos) << r.output;

  // A misspelt key of the note leaves its default unseen: refused, naming the keys there are.
  const std::string misspelt = "{\"warnigns\": [\"x\"]," + boxNote.substr(boxNote.find('{') + 1);
  dir.write("suite/box/box.json", misspelt);
  r = run("test suite --filter box", dir.path());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("box.json: unknown key warnigns (mode, scene"), std::string::npos)
      << r.output;
  dir.write("suite/box/box.json", boxNote);
  EXPECT_EQ(run("test suite --filter box -q", dir.path()).code, 0);

  // Folders that do not exist are usage errors, and an unwritable --junit is found before any
  // case runs.
  EXPECT_EQ(run("test nothere", dir.path()).code, 1);
  EXPECT_EQ(run("test suite --references nothere", dir.path()).code, 1);
  dir.write("file", "");
  r = run("test suite --junit file/out.xml", dir.path());
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("--junit: cannot write file/out.xml"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("cases:"), std::string::npos) << "no case ran\n" << r.output;
}

// README: threshold mode renders the test with the reference's own seed and spp, so a scene
// whose spp or seed changed since --update still compares like with like (the note's
// "generated" was written and never read). Note values of the wrong type are refused.
TEST(TestCommand, ThresholdModeRendersAtTheReferencesSeedAndSpp) {
  TempDir dir;
  writeCase(dir, "box", "0.8 0.2 0.1");
  ASSERT_EQ(run("test suite --update", dir.path()).code, 0);
  const std::string scene = readText(dir.path() / "suite/box/box.toml");
  const size_t at = scene.find("spp = 4");
  ASSERT_NE(at, std::string::npos) << scene;
  dir.write("suite/box/box.toml", scene.substr(0, at) + "seed = 5\nspp = 8" + scene.substr(at + 7));
  auto r = run("test suite", dir.path());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("1 cases: 1 passed, 0 warned"), std::string::npos) << r.output;
  // The same scene rendered at its new settings is another image: the pin is what passed.
  r = run("render suite/box/box.toml -o new.exr --no-preview", dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  r = run("compare suite/box/box.exr new.exr", dir.path());
  EXPECT_NE(r.code, 0) << r.output;

  // Lists of strings and the generated record: another type is an error, not a default.
  const std::string note = readText(dir.path() / "suite/box/box.json");
  const auto withKey = [&](const std::string& member) {
    return "{" + member + "," + note.substr(note.find('{') + 1);
  };
  for (const auto& [member, says] : std::vector<std::pair<std::string, std::string>>{
           {"\"overrides\": \"render.width=32\"", "overrides must be a list of strings"},
           {"\"reference_overrides\": [32]", "reference_overrides must be a list of strings"}}) {
    dir.write("suite/box/box.json", withKey(member));
    r = run("test suite", dir.path());
    EXPECT_EQ(r.code, 2) << member << "\n" << r.output;
    EXPECT_NE(r.output.find(says), std::string::npos) << r.output;
  }
  // The same for values written in place of --update's own.
  for (const auto& [from, to, says] : std::vector<std::array<std::string, 3>>{
           {"\"warnings\": []", "\"warnings\": \"x\"", "warnings must be a list of strings"},
           {"\"spp\": 4", "\"spp\": \"4\"", "generated must be the object --update writes"}}) {
    std::string edited = note;
    const size_t at = edited.find(from);
    ASSERT_NE(at, std::string::npos) << from << "\n" << note;
    edited.replace(at, from.size(), to);
    dir.write("suite/box/box.json", edited);
    r = run("test suite", dir.path());
    EXPECT_EQ(r.code, 2) << to << "\n" << r.output;
    EXPECT_NE(r.output.find(says), std::string::npos) << r.output;
  }
}

// The JUnit file declares UTF-8: a case folder named in Latin-1 ("caf\xe9") made it
// ill-formed. And --junit never replaces a case's own files.
TEST(TestCommand, JunitIsWellFormedAndNeverReplacesACaseFile) {
  TempDir dir;
  // (The scene file is UTF-8, as TOML requires: only the folder and file names are Latin-1.)
  writeCase(dir, "latin", "0.8 0.2 0.1");
  const std::string latin1 = "caf\xe9";
  fs::create_directories(dir.path() / "suite" / latin1);
  fs::rename(dir.path() / "suite/latin/latin.toml",
             dir.path() / "suite" / latin1 / (latin1 + ".toml"));
  for (const char* file : {"latin.obj", "latin.mtl"})
    fs::rename(dir.path() / "suite/latin" / file, dir.path() / "suite" / latin1 / file);
  fs::remove(dir.path() / "suite/latin");
  writeCase(dir, "a&b", "0.1 0.3 0.8");
  ASSERT_EQ(run("test suite --update", dir.path()).code, 0);
  auto r = run("test suite --junit out.xml", dir.path());
  EXPECT_EQ(r.code, 0) << r.output;
  const Junit j = parseJunit(dir.path() / "out.xml");
  EXPECT_EQ(j.cases, 2);
  EXPECT_EQ(j.verdict.count("caf\\xe9"), 1u);
  EXPECT_EQ(j.verdict.count("a&b"), 1u);

  const std::string reference = readText(dir.path() / "suite/a&b/a&b.exr");
  for (const std::string target : {"'suite/a&b/a&b.exr'", "'suite/a&b/a&b.json'"}) {
    r = run("test suite --junit " + target, dir.path());
    EXPECT_EQ(r.code, 1) << target << "\n" << r.output;
    EXPECT_NE(r.output.find("case a&b's"), std::string::npos) << r.output;
  }
  EXPECT_EQ(readText(dir.path() / "suite/a&b/a&b.exr"), reference);
  EXPECT_EQ(run("test suite", dir.path()).code, 0);
}

// Every case gets its own page: names that map to one file name ("a b", "a_b", "A_B" on a
// case-folding file system) or to the index's ("index") overwrote each other.
TEST(TestReport, EachCaseHasItsOwnPage) {
  TempDir dir;
  const std::vector<std::string> names = {"a b", "a_b", "A_B", "index"};
  for (const std::string& n : names) writeCase(dir, n, "0.8 0.2 0.2");
  ASSERT_EQ(run("test suite --update -q", dir.path()).code, 0);
  ASSERT_EQ(run("test suite --report rep -q", dir.path()).code, 0);
  const std::string index = readText(dir.path() / "rep/index.html");
  std::set<std::string> pages;
  for (size_t at = 0; (at = index.find("<a href=\"", at)) != std::string::npos;) {
    at += 9;
    pages.insert(index.substr(at, index.find('"', at) - at));
  }
  EXPECT_EQ(pages.size(), names.size()) << index;
  EXPECT_EQ(pages.count("index.html"), 0u);
  for (const std::string& page : pages) {
    const std::string html = readText(dir.path() / "rep" / page);
    EXPECT_NE(html.find("<h1>"), std::string::npos) << page;
    EXPECT_NE(html.find("All cases"), std::string::npos) << page << " is a case page";
  }
}

// The report's pages name no file or URL outside themselves: every src and href is a data: URI,
// an anchor or a sibling page.
void expectSelfContained(const std::string& html) {
  const std::regex link("(src|href)=\"([^\"]*)\"");
  int links = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), link); it != std::sregex_iterator();
       ++it, ++links) {
    const std::string target = (*it)[2];
    EXPECT_TRUE(target.rfind("data:image/png;base64,", 0) == 0 ||
                std::regex_match(target, std::regex("[A-Za-z0-9._-]+\\.html")))
        << target.substr(0, 80);
  }
  EXPECT_GT(links, 0);
  EXPECT_EQ(html.find("http:"), std::string::npos);
  EXPECT_EQ(html.find("https:"), std::string::npos);
}

// Added to a copy of a case page: checks that each image decoded, clicks the flip
// control and compares the flip image's pixels before and after, moves the slider, and writes
// the findings into the DOM for --dump-dom.
const char* kBrowserCheck = R"(<script>
window.addEventListener('load', function () {
  const out = {};
  try {
    // Everything runs in the load handler itself, so that --dump-dom sees its result however
    // slow the machine: the load event waits for the page's images, and the flip image's new
    // source is one of them already decoded (the HTML spec's list of available images makes
    // the swap synchronous).
    const images = Array.from(document.images);
    out.images = images.length;
    out.decoded = images.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
    const flip = document.getElementById('flip-image');
    function pixels() {
      const c = document.createElement('canvas');
      c.width = flip.naturalWidth; c.height = flip.naturalHeight;
      const g = c.getContext('2d');
      g.drawImage(flip, 0, 0);
      return Array.from(g.getImageData(0, 0, c.width, c.height).data);
    }
    const before = pixels();
    document.getElementById('flip-button').click();
    out.flipComplete = flip.complete;
    const after = pixels();
    out.flipWidth = flip.naturalWidth;
    out.label = document.getElementById('flip-label').textContent;
    out.pixelsChanged = before.some(function (v, k) { return v !== after[k]; });
    document.getElementById('flip-button').click();
    const back = pixels();
    out.backToReference = back.every(function (v, k) { return v === before[k]; });
    const slider = document.getElementById('slider-input');
    slider.value = 20;
    slider.dispatchEvent(new Event('input'));
    out.clip = document.getElementById('slider-reference').style.clipPath;
  } catch (e) {
    out.exception = String(e);
  }
  const pre = document.createElement('pre');
  pre.id = 'browser-check';
  pre.textContent = 'BROWSER-CHECK ' + JSON.stringify(out) + ' END';
  document.body.appendChild(pre);
});
</script>
)";

std::string chromiumBinary() {
  for (const char* name : {"chromium", "chromium-browser"}) {
    const std::string cmd = std::string("command -v ") + name + " >/dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) return name;
  }
  return {};
}

// Runs headless Chromium on `page` and returns the dumped DOM ("" and `error` when it failed).
std::string dumpDom(const std::string& chromium, const fs::path& page, const fs::path& profile,
                    std::string& error) {
  const fs::path err = profile.parent_path() / "chromium.err";
  const std::string cmd = "timeout 120 " + chromium +
                          " --headless --disable-gpu --no-sandbox --no-first-run "
                          "--disable-extensions --user-data-dir='" +
                          profile.string() + "' --virtual-time-budget=10000 --dump-dom 'file://" +
                          page.string() + "' 2>'" + err.string() + "'";
  FILE* p = popen(cmd.c_str(), "r");
  std::string dom;
  char buf[4096];
  size_t n;
  while (p && (n = fread(buf, 1, sizeof buf, p)) > 0) dom.append(buf, n);
  const int status = p ? pclose(p) : -1;
  if (status != 0 || dom.empty()) {
    const std::string stderrText = readText(err);
    error = "chromium exited with status " + std::to_string(status) + ": " +
            stderrText.substr(stderrText.size() > 600 ? stderrText.size() - 600 : 0);
    return {};
  }
  return dom;
}

TEST(TestReport, PagesAreSelfContainedAndWorkInHeadlessChromium) {
  TempDir dir;
  writeCase(dir, "box", "0.8 0.2 0.1");
  writeCase(dir, "plane", "0.1 0.3 0.8");
  ASSERT_EQ(run("test suite --update -q", dir.path()).code, 0);
  writeCase(dir, "box", "0.8 0.3 0.1");
  const auto r = run("test suite --report report -q", dir.path());
  EXPECT_EQ(r.code, 2) << r.output;
  const std::string index = readText(dir.path() / "report/index.html");
  const std::string page = readText(dir.path() / "report/box.html");
  ASSERT_FALSE(index.empty());
  ASSERT_FALSE(page.empty());
  EXPECT_NE(index.find("href=\"box.html\""), std::string::npos);
  EXPECT_NE(index.find("href=\"plane.html\""), std::string::npos);
  EXPECT_NE(page.find("FAILURE"), std::string::npos);
  for (const char* id :
       {"id=\"reference-image\"", "id=\"test-image\"", "id=\"difference-image\"", "id=\"flip-map\"",
        "id=\"flip-button\"", "id=\"slider-input\"", "id=\"numbers\"", "id=\"regions\""})
    EXPECT_NE(page.find(id), std::string::npos) << id;
  expectSelfContained(index);
  expectSelfContained(page);

  const std::string chromium = chromiumBinary();
  if (chromium.empty())
    GTEST_SKIP() << "no chromium on PATH (Debian: apt-get install chromium, as "
                    "tools/install-deps.sh does): the report was checked as text only";
  std::string checked = page;
  const size_t end = checked.rfind("</body>");
  ASSERT_NE(end, std::string::npos);
  checked.insert(end, kBrowserCheck);
  const fs::path copy = dir.write("report/box-check.html", checked);
  std::string error;
  const std::string dom = dumpDom(chromium, copy, dir.path() / "profile", error);
  if (dom.empty()) GTEST_SKIP() << "chromium could not run: " << error;
  const size_t at = dom.find("BROWSER-CHECK {");
  ASSERT_NE(at, std::string::npos) << "the check script wrote nothing:\n" << dom.substr(0, 2000);
  const std::string result = dom.substr(at, dom.find(" END", at) - at);
  std::cout << "what the browser saw: " << result << "\n";
  EXPECT_EQ(result.find("exception"), std::string::npos) << result;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(result, m, std::regex("\"images\":(\\d+),\"decoded\":(\\d+)")))
      << result;
  EXPECT_EQ(m[1], m[2]) << "images that did not decode: " << result;
  EXPECT_GE(std::stoi(m[1]), 7) << result;  // 4 panels, the flip image, the slider's two
  EXPECT_NE(result.find("\"flipComplete\":true"), std::string::npos) << result;
  EXPECT_NE(result.find("\"label\":\"test\""), std::string::npos) << result;
  EXPECT_NE(result.find("\"pixelsChanged\":true"), std::string::npos) << result;
  EXPECT_NE(result.find("\"backToReference\":true"), std::string::npos) << result;
  EXPECT_NE(result.find("\"clip\":\"inset(0px 80% 0px 0px)\""), std::string::npos) << result;
  EXPECT_EQ(result.find("\"flipWidth\":0"), std::string::npos) << result;

  // The index loads too, and its links lead to the pages.
  const std::string indexDom =
      dumpDom(chromium, dir.path() / "report/index.html", dir.path() / "profile", error);
  ASSERT_FALSE(indexDom.empty()) << error;
  EXPECT_NE(indexDom.find("box.html"), std::string::npos);
}

}  // namespace
}  // namespace illum
