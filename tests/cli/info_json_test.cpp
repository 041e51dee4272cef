// `illum info` tells everything, and `--progress json` makes every stderr line JSON (first-contact
// issue): the info --json report checked against docs/info-schema.json, info and the render
// summary counting lights the same way, and the JSON stderr mode on success, warnings and errors.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "cli_support.h"
#include "core/diagnostics.h"
#include "core/json.h"
#include "core/utf8.h"
#include "film/exr_io.h"
#include "json_events.h"
#include "test_scene.h"

namespace illum {
namespace {

using namespace cli_support;
using json_events::firstEvent;
using json_events::jsonLines;
using testing::TempDir;

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A validator for the subset of JSON Schema that docs/info-schema.json uses: type (with
// "integer"), enum, required, properties, additionalProperties: false, items, minItems,
// maxItems, minimum and local $refs. Appends "path: what" for every violation.
class SchemaCheck {
 public:
  explicit SchemaCheck(const Json& root) : root_(root) {}

  std::vector<std::string> check(const Json& value) {
    errors_.clear();
    visit(root_, value, "$");
    return errors_;
  }

 private:
  static bool hasType(const Json& v, const std::string& type) {
    if (type == "null") return v.isNull();
    if (type == "boolean") return v.type() == Json::Type::Bool;
    if (type == "string") return v.isString();
    if (type == "array") return v.isArray();
    if (type == "object") return v.isObject();
    if (type == "number") return v.type() == Json::Type::Number;
    if (type == "integer")
      return v.type() == Json::Type::Number && v.number() == std::floor(v.number());
    return false;
  }

  void visit(const Json& schema, const Json& v, const std::string& path) {
    if (const Json* ref = schema.find("$ref")) {
      const std::string prefix = "#/$defs/";
      ASSERT_EQ(ref->string().rfind(prefix, 0), 0u) << ref->string();
      const Json* def = root_.find("$defs")->find(ref->string().substr(prefix.size()));
      ASSERT_NE(def, nullptr) << ref->string();
      visit(*def, v, path);
      return;
    }
    if (const Json* type = schema.find("type")) {
      bool ok = false;
      if (type->isArray())
        for (const Json& t : type->items()) ok = ok || hasType(v, t.string());
      else
        ok = hasType(v, type->string());
      if (!ok) {
        errors_.push_back(path + ": not of type " + type->compactDump());
        return;
      }
    }
    if (const Json* options = schema.find("enum")) {
      bool ok = false;
      for (const Json& o : options->items()) ok = ok || o.compactDump() == v.compactDump();
      if (!ok)
        errors_.push_back(path + ": " + v.compactDump() + " not in " + options->compactDump());
    }
    if (const Json* minimum = schema.find("minimum"))
      if (v.type() == Json::Type::Number && v.number() < minimum->number())
        errors_.push_back(path + ": below " + minimum->compactDump());
    if (v.isObject()) {
      for (const std::string& key : schema.strings("required"))
        if (!v.find(key)) errors_.push_back(path + ": lacks required '" + key + "'");
      const Json* props = schema.find("properties");
      const Json* additional = schema.find("additionalProperties");
      for (const auto& [key, member] : v.members()) {
        const Json* sub = props ? props->find(key) : nullptr;
        if (sub)
          visit(*sub, member, path + "." + key);
        else if (additional && additional->type() == Json::Type::Bool && !additional->boolean())
          errors_.push_back(path + ": unexpected member '" + key + "'");
      }
    }
    if (v.isArray()) {
      const size_t n = v.items().size();
      if (const Json* m = schema.find("minItems"); m && double(n) < m->number())
        errors_.push_back(path + ": fewer than " + m->compactDump() + " items");
      if (const Json* m = schema.find("maxItems"); m && double(n) > m->number())
        errors_.push_back(path + ": more than " + m->compactDump() + " items");
      if (const Json* items = schema.find("items"))
        for (size_t i = 0; i < n; ++i)
          visit(*items, v.items()[i], path + "[" + std::to_string(i) + "]");
    }
  }

  const Json& root_;
  std::vector<std::string> errors_;
};

Json loadSchema() {
  Json schema;
  const std::string err =
      Json::parse(readText(fs::path(ILLUM_SOURCE_DIR) / "docs" / "info-schema.json"), schema);
  EXPECT_EQ(err, "");
  return schema;
}

// `illum info ARGS --json` in `dir`: the report (stdout) parsed, stderr apart.
Json infoJson(const std::string& args, const fs::path& dir, int* code = nullptr) {
  const CommandResult r = run("info " + args + " --json >info.json", dir);
  if (code) *code = r.code;
  Json report;
  EXPECT_EQ(Json::parse(readText(dir / "info.json"), report), "") << args << "\n" << r.output;
  return report;
}

// A scene with one light of each kind, an environment map that is missing, AOVs and outputs.
void writeLitScene(const TempDir& dir) {
  dir.write("box.obj",
            "mtllib box.mtl\nv -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nv -0.2 1.9 -0.2\n"
            "v 0.2 1.9 -0.2\nv 0.2 1.9 0.2\nv -0.2 1.9 0.2\nusemtl floor\nf 1 4 3 2\n"
            "usemtl lamp\nf 5 6 7 8\n");
  dir.write("box.mtl",
            "newmtl floor\nKd 0.5 0.5 0.5\nd 0.75\nTr 0.25\nillum 1\n"
            "newmtl lamp\nKd 0 0 0\nKe 4 4 4\nd 1\nTr 0.5\n");
  dir.write("lit.toml",
            "obj = \"box.obj\"\n[camera]\nfrom = [0.0, 1.0, 4.0]\nto = [0.0, 0.5, 0.0]\n"
            "fov = 35.0\n[render]\nwidth = 40\nheight = 30\nspp = 8\nseed = 7\n"
            "[output]\nfile = \"lit.exr\"\npreview = \"lit.png\"\naovs = [\"albedo\"]\n"
            "[[light]]\ntype = \"point\"\nposition = [0.0, 3.0, 0.0]\nintensity = 2.0\n"
            "[[light]]\ntype = \"spot\"\nposition = [1.0, 3.0, 0.0]\n"
            "direction = [0.0, -1.0, 0.0]\n"
            "[[light]]\ntype = \"sphere\"\nposition = [-1.0, 3.0, 0.0]\nradius = 0.2\n"
            "[environment]\nmap = \"missing-sky.exr\"\n");
}

TEST(InfoJson, TheReportMatchesItsSchemaForBareObjsAndSceneFiles) {
  const Json schema = loadSchema();
  SchemaCheck check(schema);
  TempDir dir;
  writeLitScene(dir);
  dir.write("bare.obj",
            "mtllib nowhere.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nf 1 2 3\n"
            "f 1 3 4\nf 1 4 2\nf 2 4 3\nl 1 2\ncurv 0 1 1 2\n");
  dir.write("textured.obj",
            "mtllib t.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl t\n"
            "f 1/1 2/2 3/3\n");
  dir.write("t.mtl", "newmtl t\nKd 1 1 1\nmap_Kd -s 2 2 1 missing.png\n");
  for (const std::string args :
       {"lit.toml", "bare.obj", "textured.obj", "bare.obj --up z -o x.png"}) {
    int code = -1;
    const Json report = infoJson(args, dir.path(), &code);
    EXPECT_EQ(code, 0) << args;
    const std::vector<std::string> errors = check.check(report);
    EXPECT_TRUE(errors.empty()) << args << ":\n"
                                << [&] {
                                     std::string s;
                                     for (const auto& e : errors) s += e + "\n";
                                     return s;
                                   }();
  }
  // The check can fail: a report without its camera, or with a wrong type, is refused.
  Json broken = infoJson("lit.toml", dir.path());
  broken.erase("camera");
  broken["render"]["spp"] = "many";
  const std::vector<std::string> errors = check.check(broken);
  ASSERT_EQ(errors.size(), 2u);
  const std::string both = errors[0] + "\n" + errors[1];
  EXPECT_NE(both.find("$.render.spp: not of type"), std::string::npos) << both;
  EXPECT_NE(both.find("lacks required 'camera'"), std::string::npos) << both;
}

// Whether `text` is UTF-8 without control characters other than newlines (what a terminal may
// be given); "" if so, else where it is not.
std::string unsafeByte(const std::string& text) {
  for (size_t i = 0; i < text.size();) {
    const Utf8Sequence seq = utf8SequenceAt(text, i);
    if (seq.length == 0 || (isControlCharacter(seq.code) && seq.code != '\n'))
      return "byte " + std::to_string(i) + " near '" +
             printable(text.substr(i > 20 ? i - 20 : 0, 40)) + "'";
    i += seq.length;
  }
  return {};
}

// Each mtllib reference row names the file it loaded: libraries of one file name in two folders
// are told apart, a name found without regard to case shows the file found, and a name with a
// space that names one file (§4.10) is one row.
TEST(InfoJson, LibraryRowsShowTheFileEachReferenceLoaded) {
  TempDir dir;
  dir.write("a/x.mtl", "newmtl a\nKd 1 0 0\n");
  dir.write("b/x.mtl", "newmtl b\nKd 0 1 0\n");
  dir.write("lower.mtl", "newmtl c\nKd 0 0 1\n");
  dir.write("my lib.mtl", "newmtl d\nKd 1 1 0\n");
  dir.write("s.obj",
            "mtllib a/x.mtl\nmtllib b/x.mtl\nmtllib LOWER.MTL\nmtllib my lib.mtl\n"
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const Json report = infoJson("s.obj", dir.path());
  const auto& rows = report.find("obj")->find("mtllibs")->items();
  const std::vector<std::pair<std::string, std::string>> want = {{"a/x.mtl", "./a/x.mtl"},
                                                                 {"b/x.mtl", "./b/x.mtl"},
                                                                 {"LOWER.MTL", "./lower.mtl"},
                                                                 {"my lib.mtl", "./my lib.mtl"}};
  ASSERT_EQ(rows.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(rows[i].find("name")->string(), want[i].first) << i;
    EXPECT_EQ(rows[i].find("line")->number(), double(i + 1)) << i;
    ASSERT_FALSE(rows[i].find("path")->isNull()) << i;
    EXPECT_EQ(rows[i].find("path")->string(), want[i].second) << i;
  }
  const CommandResult text = run("info s.obj", dir.path());
  EXPECT_NE(text.output.find("mtllib    b/x.mtl (line 2) -> ./b/x.mtl\n"), std::string::npos)
      << text.output;
  EXPECT_NE(text.output.find("mtllib    my lib.mtl (line 4) -> ./my lib.mtl\n"), std::string::npos)
      << text.output;
}

// Names from files (groups, usemtl, materials, mtllib and texture paths) and scene-file strings
// with control characters and bytes that are not UTF-8 (README, Security): every warning, the
// info text and the info JSON carry them escaped, and the JSON is valid UTF-8 that still
// matches its schema. The ESC of `usemtl \x1b[31mred` reached the terminal raw.
TEST(InfoJson, NamesWithControlBytesAreEscapedInEveryForm) {
  TempDir dir;
  dir.write("ctrl.obj",
            "mtllib lib\x1b[1m.mtl ctrl.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1 2 3\n"
            "g \xff\xfe\x01"
            "bad\no obj\xc2\x9b\nusemtl \x1b[31mred\nf 1/1 2/1 3/1\nusemtl m\x07\nf 1/1 2/1 3/1\n");
  dir.write("ctrl.mtl", "newmtl m\x07\nKd 1 1 1\nmap_Kd tex\x1b]0;x.png\n");
  dir.write("ctrl.toml",
            "obj = \"ctrl.obj\"\n[output]\nfile = \"out\\u001b[2J.exr\"\naovs = [\"albedo\"]\n");
  const CommandResult render =
      run("render ctrl.obj -o u.exr --res 8x8 --spp 1 --no-preview -q", dir.path());
  EXPECT_EQ(render.code, 0) << render.output;
  const CommandResult text = run("info ctrl.obj", dir.path());
  EXPECT_EQ(text.code, 0) << text.output;
  const CommandResult scene = run("info ctrl.toml", dir.path());
  EXPECT_EQ(scene.code, 0) << scene.output;
  for (const CommandResult* r : {&render, &text, &scene})
    EXPECT_EQ(unsafeByte(r->output), "") << r->output;
  for (const char* shown : {"'\\x1b[31mred' is not defined", "lib\\x1b[1m.mtl", "tex\\x1b]0;x.png"})
    EXPECT_NE(render.output.find(shown), std::string::npos) << shown << "\n" << render.output;
  for (const char* shown : {"{\\xff\\xfe\\x01bad}", "obj\\xc2\\x9b", "m\\x07", "lib\\x1b[1m.mtl"})
    EXPECT_NE(text.output.find(shown), std::string::npos) << shown << "\n" << text.output;
  EXPECT_NE(scene.output.find("out\\x1b[2J.exr"), std::string::npos) << scene.output;

  const Json schema = loadSchema();
  SchemaCheck check(schema);
  for (const char* args : {"ctrl.obj", "ctrl.toml"}) {
    run(std::string("info ") + args + " --json >info.json", dir.path());
    const std::string json = readText(dir.path() / "info.json");
    EXPECT_EQ(unsafeByte(json), "") << json;
    const Json report = infoJson(args, dir.path());
    EXPECT_TRUE(check.check(report).empty()) << args;
    // Control characters are \u00XX escapes and keep their value; a byte that is not UTF-8 is
    // the text \xNN.
    if (std::string(args) == "ctrl.obj") {
      EXPECT_EQ(report.find("obj")->find("group_sets")->items()[1].items()[0].string(),
                "\\xff\\xfe\x01"
                "bad");
      EXPECT_EQ(report.find("materials")->items()[1].find("name")->string(), "m\x07");
    } else {
      EXPECT_NE(report.find("outputs")->find("file")->string().find("out\x1b[2J.exr"),
                std::string::npos);
    }
  }
}

TEST(InfoJson, ItTellsTheCameraSettingsLightsEnvironmentAndOutputs) {
  TempDir dir;
  writeLitScene(dir);
  const Json r = infoJson("lit.toml --spp 16", dir.path());
  const Json& cam = *r.find("camera");
  EXPECT_FALSE(cam.find("auto")->boolean());
  EXPECT_EQ(cam.find("position")->compactDump(), "[0,1,4]");
  EXPECT_EQ(cam.find("target")->compactDump(), "[0,0.5,0]");
  EXPECT_DOUBLE_EQ(cam.find("fov")->number(), 35.0);
  const Json& render = *r.find("render");
  EXPECT_EQ(render.find("width")->number(), 40);
  EXPECT_EQ(render.find("height")->number(), 30);
  EXPECT_EQ(render.find("spp")->number(), 16) << "the command line's shorthands apply";
  EXPECT_EQ(render.find("seed")->number(), 7);
  const Json& lights = *r.find("lights");
  EXPECT_EQ(lights.find("emissive_triangles")->number(), 2);
  EXPECT_EQ(lights.find("lights")->items().size(), 3u);
  EXPECT_EQ(lights.find("count")->number(), 5);
  EXPECT_EQ(lights.find("lights")->items()[1].find("type")->string(), "spot");
  const Json& env = *r.find("environment");
  EXPECT_EQ(env.find("kind")->string(), "map");
  EXPECT_NE(env.find("map")->string().find("missing-sky.exr"), std::string::npos);
  const Json& out = *r.find("outputs");
  EXPECT_EQ(out.find("from")->string(), "output.file");
  EXPECT_NE(out.find("file")->string().find("lit.exr"), std::string::npos);
  EXPECT_NE(out.find("preview")->string().find("lit.png"), std::string::npos);
  EXPECT_EQ(out.find("aovs")->compactDump(), "[\"albedo\"]");

  // The unused default material is not listed; d and Tr that agree give no note, those that
  // disagree say so.
  const auto& materials = r.find("materials")->items();
  ASSERT_EQ(materials.size(), 2u);
  for (const Json& m : materials) EXPECT_NE(m.find("name")->string(), "(default)");
  auto notes = [](const Json& m) { return m.find("notes")->compactDump(); };
  EXPECT_EQ(notes(materials[0]).find("Tr"), std::string::npos) << notes(materials[0]);
  EXPECT_NE(notes(materials[1]).find("disagree"), std::string::npos) << notes(materials[1]);

  // The text form says the same.
  const CommandResult text = run("info lit.toml", dir.path());
  EXPECT_EQ(text.code, 0) << text.output;
  for (const char* says :
       {"camera      perspective from (0, 1, 4) to (0, 0.5, 0)", "from the scene file",
        "40x30, 8 spp", "5 lights", "1 spot light", "environment: none (map unreadable)",
        "lit.exr (output.file)", "AOVs albedo"})
    EXPECT_NE(text.output.find(says), std::string::npos) << says << "\n" << text.output;
  EXPECT_EQ(text.output.find("(default)"), std::string::npos) << text.output;
}

// A shadow matte is invisible to every ray (obj-mtl-spec.md §2.3.5), so its Ke lights nothing:
// info and the render's summary counted its triangles as lights and listed its emission.
TEST(InfoJson, AShadowMattesKeIsUnusedAndNoLight) {
  TempDir dir;
  dir.write("m.mtl",
            "newmtl floor\nKd 0.5 0.5 0.5\nillum 1\nnewmtl lamp\nKd 0 0 0\nKe 10 10 10\n"
            "illum 10\n");
  dir.write("m.obj",
            "mtllib m.mtl\nv -2 0 -2\nv 2 0 -2\nv 2 0 2\nv -2 0 2\nusemtl floor\nf 1 4 3 2\n"
            "v -0.5 1 -0.5\nv 0.5 1 -0.5\nv 0.5 1 0.5\nv -0.5 1 0.5\nusemtl lamp\nf 5 6 7 8\n");
  const CommandResult r = run("info m.obj", dir.path());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("m.mtl:4: warning: material 'lamp': Ke is unused: illum 10 is a "
                          "shadow matte and emits nothing"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("emissive triangle"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("emission(Ke"), std::string::npos) << r.output;
}

// Two materials read one image with different channels: each map's line tells its own (it
// told the last registration's of the file), and map_d naming map_Kd's own RGBA file reads
// the alpha (spec §5 item 39).
TEST(InfoJson, EachMapTellsTheChannelItsMaterialReads) {
  TempDir dir;
  ImageRGBA rgba(4, 4);
  for (float& v : rgba.pixels) v = 0.5f;
  ASSERT_EQ(writeExr(dir.path() / "cut.exr", rgba, {}), "");
  const std::string quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n";
  for (const bool luminanceFirst : {true, false}) {
    const std::string a = "newmtl a\nKd 1 0 0\nmap_d -imfchan m cut.exr\n";
    const std::string b = "newmtl b\nKd 0 1 0\nmap_d cut.exr\n";
    const std::string c = "newmtl c\nKd 0 0 1\nmap_Kd cut.exr\nmap_d cut.exr\n";
    dir.write("s.mtl", luminanceFirst ? b + a + c : a + b + c);
    dir.write("s.obj",
              "mtllib s.mtl\n" + quad +
                  "usemtl a\nf 1/1 2/2 3/3\nusemtl b\nf 1/1 3/3 4/4\nusemtl c\nf 1/1 2/2 4/4\n");
    const Json report = infoJson("s.obj", dir.path());
    std::map<std::string, std::string> channelOf;
    for (const Json& m : report.find("materials")->items())
      for (const Json& map : m.find("maps")->items())
        if (map.find("slot")->string() == "map_d")
          channelOf[m.find("name")->string()] = map.find("channel")->string();
    EXPECT_EQ(channelOf["a"], "m") << luminanceFirst;
    EXPECT_EQ(channelOf["b"], "l") << luminanceFirst;
    EXPECT_EQ(channelOf["c"], "m") << luminanceFirst;
  }
}

TEST(InfoJson, InfoAndTheRenderSummaryCountLightsTheSameWay) {
  TempDir dir;
  writeLitScene(dir);
  dir.write("bare.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n");
  for (const std::string scene : {"lit.toml", "bare.obj"}) {
    const Json report = infoJson(scene, dir.path());
    const CommandResult r =
        run("render " + scene + " -o out.exr --res 16x16 --spp 1 --no-preview --progress json",
            dir.path());
    ASSERT_EQ(r.code, 0) << r.output;
    const std::vector<Json> events = jsonLines(r.output);
    const Json* start = firstEvent(events, "start");
    ASSERT_NE(start, nullptr) << r.output;
    EXPECT_EQ(start->find("lights")->number(), report.find("lights")->find("count")->number())
        << scene;
    EXPECT_EQ(start->find("lights_text")->string(),
              report.find("lights")->find("summary")->string())
        << scene;
  }
}

TEST(InfoJson, ProgressJsonMakesEveryStderrLineAnEvent) {
  TempDir dir;
  writeLitScene(dir);
  // Success with warnings (the missing environment map, the unknown keyword).
  dir.write("warn.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nfrobnicate 1\nf 1 2 3\n");
  CommandResult r = run("render warn.obj -o w.exr --res 8x8 --spp 2 --progress json", dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  std::vector<Json> events = jsonLines(r.output);
  bool sawKeyword = false;
  for (const Json& e : events)
    if (e.find("event")->string() == "warning" && e.find("line") && e.find("line")->number() == 4 &&
        e.find("file")->string().find("warn.obj") != std::string::npos)
      sawKeyword = true;
  EXPECT_TRUE(sawKeyword) << "the unknown keyword's warning with its file and line\n" << r.output;
  const Json* summary = firstEvent(events, "summary");
  ASSERT_NE(summary, nullptr) << r.output;
  EXPECT_NE(summary->find("wrote")->compactDump().find("w.exr"), std::string::npos);
  EXPECT_EQ(summary->find("spp_min")->number(), 2);
  EXPECT_NE(firstEvent(events, "progress"), nullptr);

  // More threads than cores: they are all used, and TBB says nothing on stderr of its own (it
  // printed "TBB Warning: The number of workers is currently limited to ...").
  const int threads = int(std::max(1u, std::thread::hardware_concurrency())) + 1;
  r = run(fmt::format("render warn.obj -o t.exr --res 8x8 --spp 2 --progress json --threads {}",
                      threads),
          dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  events = jsonLines(r.output);
  summary = firstEvent(events, "summary");
  ASSERT_NE(summary, nullptr) << r.output;
  EXPECT_EQ(summary->find("threads")->number(), threads);

  // A load error, a usage error and a bad --set: still one event per line, level error.
  for (const std::string args :
       {"render missing.obj --progress json", "render warn.obj --progress json --bogus",
        "render lit.toml --progress json --set render.spp=x",
        "render --progress=json lit.toml --res 0x0"}) {
    r = run(args, dir.path());
    EXPECT_NE(r.code, 0) << args;
    events = jsonLines(r.output);
    ASSERT_FALSE(events.empty()) << args;
    bool sawError = false;
    for (const Json& e : events)
      if (const Json* level = e.find("level"); level && level->string() == "error") sawError = true;
    EXPECT_TRUE(sawError) << args << "\n" << r.output;
  }
  // Without json, the same warning is text.
  r = run("render warn.obj -o w2.exr --res 8x8 --spp 2 --progress lines", dir.path());
  EXPECT_NE(r.output.find("warn.obj:4"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("{\"event\""), std::string::npos) << r.output;
}

}  // namespace
}  // namespace illum
