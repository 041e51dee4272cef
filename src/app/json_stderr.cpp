#include "app/json_stderr.h"

#include <atomic>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <mutex>
#include <streambuf>

namespace illum {

namespace {

std::atomic<bool> gActive{false};
std::atomic<const char*> gDefaultLevel{"info"};
std::mutex gWriteMutex;  // one event is one write: lines from threads never interleave

void writeLine(const std::string& line) {
  std::lock_guard lock(gWriteMutex);
  std::fwrite(line.data(), 1, line.size(), stderr);
  std::fputc('\n', stderr);
  std::fflush(stderr);
}

const char* levelOf(const std::string& text) {
  // "illum: error: ...", "illum render: error: ...", "file:3: error: ..."
  if (text.find("error: ") != std::string::npos) return "error";
  if (text.find("warning: ") != std::string::npos) return "warning";
  return gDefaultLevel.load();
}

}  // namespace

// Collects what is written to std::cerr and hands over whole lines; a line that is already a
// JSON object passes as it is.
class JsonStderr::LineBuffer : public std::streambuf {
 public:
  ~LineBuffer() override { flushPartial(); }
  void flushPartial() {
    std::lock_guard lock(mutex_);
    if (!line_.empty()) emit();
  }

 protected:
  int_type overflow(int_type c) override {
    if (c == traits_type::eof()) return traits_type::not_eof(c);
    std::lock_guard lock(mutex_);
    put(char(c));
    return c;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    std::lock_guard lock(mutex_);
    for (std::streamsize i = 0; i < n; ++i) put(s[i]);
    return n;
  }

 private:
  void put(char c) {
    if (c == '\n')
      emit();
    else if (c != '\r')
      line_ += c;
  }
  void emit() {
    if (!line_.empty() && line_.front() == '{' && line_.back() == '}') {
      writeLine(line_);
    } else if (!line_.empty()) {
      Json event = Json::object();
      event["event"] = "message";
      event["level"] = levelOf(line_);
      event["text"] = line_;
      writeLine(event.compactDump());
    }
    line_.clear();
  }

  std::mutex mutex_;
  std::string line_;
};

JsonStderr::JsonStderr() : buffer_(std::make_unique<LineBuffer>()) {
  std::cerr.flush();
  previous_ = std::cerr.rdbuf(buffer_.get());
  gActive.store(true);
}

JsonStderr::~JsonStderr() {
  buffer_->flushPartial();
  std::cerr.rdbuf(previous_);
  gActive.store(false);
}

bool jsonStderr() { return gActive.load(); }

void setJsonMessageLevel(const char* level) { gDefaultLevel.store(level); }

bool argumentsAskForJson(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--progress=json") == 0) return true;
    if (std::strcmp(argv[i], "--progress") == 0 && i + 1 < argc &&
        std::strcmp(argv[i + 1], "json") == 0)
      return true;
  }
  return false;
}

void emitEvent(const Json& event) {
  if (jsonStderr()) std::cerr.flush();
  writeLine(event.compactDump());
}

Json diagnosticEvent(const Diagnostic& d) {
  Json e = Json::object();
  e["event"] = "warning";
  e["severity"] = d.severity == Severity::Error     ? "error"
                  : d.severity == Severity::Warning ? "warning"
                                                    : "note";
  if (!d.file.empty()) e["file"] = d.file;
  if (d.line > 0) e["line"] = d.line;
  if (d.column > 0) e["column"] = d.column;
  e["message"] = d.message;
  if (!d.category.empty()) e["category"] = d.category;
  return e;
}

void printDiagnostics(const Diagnostics& diagnostics, size_t first, size_t perCategory) {
  const std::vector<Diagnostic> items = diagnostics.all();
  const bool json = jsonStderr();
  std::map<std::string, size_t> seen;
  for (size_t i = first; i < items.size(); ++i) {
    const Diagnostic& d = items[i];
    if (!d.category.empty() && ++seen[d.category] > perCategory) continue;
    if (json)
      emitEvent(diagnosticEvent(d));
    else
      std::cerr << Diagnostics::format(d) << '\n';
  }
  // (What the diagnostics only counted, past kKeptPerCategory, is folded too; printed once,
  // with the load's diagnostics, which start at 0.)
  std::map<std::string, size_t> notKept;
  if (first == 0) notKept = diagnostics.folded();
  for (const auto& [category, count] : notKept) seen.try_emplace(category, 0);
  for (const auto& [category, count] : seen) {
    const size_t hidden = (count > perCategory ? count - perCategory : 0) +
                          (notKept.count(category) ? notKept.at(category) : 0);
    if (hidden == 0) continue;
    const std::string message =
        category.empty() ? std::to_string(hidden) + " more warnings of other categories not shown"
                         : std::to_string(hidden) + " more '" + category + "' warnings not shown";
    if (json) {
      Json e = Json::object();
      e["event"] = "warning";
      e["severity"] = "note";
      e["category"] = category;
      e["folded"] = uint64_t(hidden);
      e["message"] = message;
      emitEvent(e);
    } else {
      std::cerr << "note: " << message << '\n';
    }
  }
}

}  // namespace illum
