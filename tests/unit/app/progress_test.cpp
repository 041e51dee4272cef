// Progress reporting and the JSON stderr mode (app/progress.h, app/json_stderr.h), and the
// output plan: what stderr receives, captured by pointing file descriptor 2 at a file.
#include "app/progress.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "app/json_stderr.h"
#include "app/output_checks.h"
#include "scene/scene_description.h"
#include "test_scene.h"

namespace illum {
namespace {

// Everything written to stderr (C stdio and std::cerr) while it lives.
class StderrCapture {
 public:
  StderrCapture() {
    std::fflush(stderr);
    std::cerr.flush();
    saved_ = ::dup(2);
    const int fd = ::open((dir_.path() / "err.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    ::dup2(fd, 2);
    ::close(fd);
  }
  ~StderrCapture() { restore(); }
  std::string text() {
    restore();
    std::ifstream in(dir_.path() / "err.txt");
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  void restore() {
    if (saved_ < 0) return;
    std::fflush(stderr);
    std::cerr.flush();
    ::dup2(saved_, 2);
    ::close(saved_);
    saved_ = -1;
  }
  testing::TempDir dir_;
  int saved_ = -1;
};

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(Progress, DurationsAreMinutesAndSecondsOrHours) {
  EXPECT_EQ(ProgressReporter::formatDuration(0), "00:00");
  EXPECT_EQ(ProgressReporter::formatDuration(59.4), "00:59");
  EXPECT_EQ(ProgressReporter::formatDuration(61), "01:01");
  EXPECT_EQ(ProgressReporter::formatDuration(3600 + 62), "1:01:02");
  EXPECT_EQ(ProgressReporter::formatDuration(-1), "--:--");
  EXPECT_EQ(ProgressReporter::formatDuration(NAN), "--:--");
  ProgressMode mode = ProgressMode::None;
  EXPECT_TRUE(parseProgressMode("json", &mode));
  EXPECT_EQ(mode, ProgressMode::Json);
  EXPECT_FALSE(parseProgressMode("fancy", &mode));
  EXPECT_EQ(mode, ProgressMode::Json);
}

TEST(Progress, LinesModeEndsAtOneHundredPercentOnce) {
  std::atomic<uint64_t> done{0};
  StderrCapture capture;
  {
    ProgressReporter reporter(ProgressMode::Lines, &done, 1000);
    done.store(1000);
    reporter.finish();
  }
  const std::vector<std::string> got = lines(capture.text());
  ASSERT_FALSE(got.empty());
  EXPECT_NE(got.back().find("100.0%"), std::string::npos) << got.back();
  size_t hundreds = 0;
  for (const auto& l : got) {
    EXPECT_EQ(l.rfind("render: ", 0), 0u) << l;
    hundreds += l.find("100.0%") != std::string::npos;
  }
  EXPECT_EQ(hundreds, 1u);
}

TEST(JsonStderr, TextLinesBecomeMessageEventsAndEventsPassThrough) {
  StderrCapture capture;
  {
    JsonStderr json;
    EXPECT_TRUE(jsonStderr());
    std::cerr << "illum: error: something \"quoted\" went wrong\n";
    std::cerr << "plain text" << ' ' << 42 << '\n';
    std::cerr << "box.obj:3: warning: unknown keyword\n";
    Json e = Json::object();
    e["event"] = "start";
    e["spp"] = 4;
    emitEvent(e);
    std::cerr << "{\"event\":\"custom\"}\n";
    std::cerr << "no newline at the end";
  }
  EXPECT_FALSE(jsonStderr());
  const std::vector<std::string> got = lines(capture.text());
  ASSERT_EQ(got.size(), 6u) << capture.text();
  std::vector<Json> events;
  for (const auto& l : got) {
    Json j;
    ASSERT_EQ(Json::parse(l, j), "") << l;
    events.push_back(j);
  }
  EXPECT_EQ(events[0].find("level")->string(), "error");
  EXPECT_EQ(events[0].find("text")->string(), "illum: error: something \"quoted\" went wrong");
  EXPECT_EQ(events[1].find("level")->string(), "info");
  EXPECT_EQ(events[1].find("text")->string(), "plain text 42");
  EXPECT_EQ(events[2].find("level")->string(), "warning");
  EXPECT_EQ(events[3].find("event")->string(), "start");
  EXPECT_EQ(events[3].find("spp")->number(), 4);
  EXPECT_EQ(events[4].find("event")->string(), "custom");
  EXPECT_EQ(events[5].find("text")->string(), "no newline at the end");
}

TEST(JsonStderr, DiagnosticsAreWarningEventsFoldedLikeTheText) {
  Diagnostics d;
  for (int i = 1; i <= 8; ++i) d.warn("a.obj", i, 2, "bad thing", "bad-thing");
  d.warn("a.mtl", 9, 0, "other", "other");
  StderrCapture capture;
  {
    JsonStderr json;
    printDiagnostics(d);
  }
  const std::vector<std::string> got = lines(capture.text());
  ASSERT_EQ(got.size(), 7u) << capture.text();  // 5 shown, 1 other, 1 fold note
  Json first, fold;
  ASSERT_EQ(Json::parse(got[0], first), "");
  EXPECT_EQ(first.find("event")->string(), "warning");
  EXPECT_EQ(first.find("file")->string(), "a.obj");
  EXPECT_EQ(first.find("line")->number(), 1);
  EXPECT_EQ(first.find("column")->number(), 2);
  EXPECT_EQ(first.find("category")->string(), "bad-thing");
  ASSERT_EQ(Json::parse(got.back(), fold), "");
  EXPECT_EQ(fold.find("folded")->number(), 3);
  EXPECT_FALSE(fold.find("line"));
  char illum[] = "illum", progress[] = "--progress", json[] = "json", bar[] = "bar",
       joined[] = "--progress=json";
  char* separate[] = {illum, progress, json};
  char* together[] = {illum, joined};
  char* other[] = {illum, progress, bar};
  EXPECT_TRUE(argumentsAskForJson(3, separate));
  EXPECT_TRUE(argumentsAskForJson(2, together));
  EXPECT_FALSE(argumentsAskForJson(3, other));
}

TEST(OutputPlan, MinusOWinsThePreviewFollowsItAndDisplayOutputsAreThePreview) {
  SceneDescription d;
  d.objPath = "models/teapot.obj";
  OutputPlan p = planOutputs("", "", false, d);
  EXPECT_EQ(p.output, "teapot.exr");
  EXPECT_EQ(p.outputFrom, "default");
  EXPECT_TRUE(p.preview.empty());
  d.output.file = "renders/scene.exr";
  d.output.preview = "renders/scene.png";
  p = planOutputs("", "", false, d);
  EXPECT_EQ(p.output, "renders/scene.exr");
  EXPECT_EQ(p.outputFrom, "output.file");
  EXPECT_EQ(p.preview, "renders/scene.png");
  p = planOutputs("out/x.exr", "", false, d);
  EXPECT_EQ(p.outputFrom, "-o");
  EXPECT_EQ(p.preview, "out/x.png") << "the scene's preview follows -o";
  p = planOutputs("out/x.exr", "p.jpg", false, d);
  EXPECT_EQ(p.preview, "p.jpg");
  p = planOutputs("out/x.exr", "", true, d);
  EXPECT_TRUE(p.preview.empty());
  p = planOutputs("out/x.PNG", "", false, d);
  EXPECT_TRUE(p.displayOutput);
  EXPECT_FALSE(p.exrOutput);
  EXPECT_TRUE(p.preview.empty()) << "a PNG output is the preview already";
  p = planOutputs("out/x.hdr", "", false, d);
  EXPECT_FALSE(p.displayOutput || p.exrOutput);
}

}  // namespace
}  // namespace illum
