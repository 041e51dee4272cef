// `--progress json` (README, Progress): every line on stderr is one JSON object, so a farm
// script or an editor can read the stream without parsing prose.
// - Structured events: "warning" (one per diagnostic, with file, line, column and category),
//   "start" (what is rendered), "progress" (app/progress.h), "summary" (what was written);
//   lookdev's live modes add "serving", "load", "pass" and "restart" (app/lookdev_live.cpp).
// - Anything else written to std::cerr as text becomes {"event":"message","level":...,
//   "text":...}: the level is "error" for "illum...: error: ..." lines, "warning" for
//   diagnostics printed as text, else "info".
#pragma once

#include <iosfwd>
#include <memory>
#include <string>

#include "core/diagnostics.h"
#include "core/json.h"

namespace illum {

// While one exists, std::cerr's text lines are wrapped as message events. Installed by the CLI
// before it parses the rest of the command line, so that even a usage error is JSON.
class JsonStderr {
 public:
  JsonStderr();
  ~JsonStderr();
  JsonStderr(const JsonStderr&) = delete;
  JsonStderr& operator=(const JsonStderr&) = delete;

  class LineBuffer;

 private:
  std::unique_ptr<LineBuffer> buffer_;
  std::streambuf* previous_ = nullptr;
};

// True while a JsonStderr is installed.
bool jsonStderr();

// The level of text lines that name none (a usage error's help lines are "error").
void setJsonMessageLevel(const char* level);

// Whether the arguments ask for JSON progress (--progress json or --progress=json).
bool argumentsAskForJson(int argc, char** argv);

// Writes `event` (an object with an "event" member) as one line on stderr.
void emitEvent(const Json& event);

// The diagnostics on stderr: as text (Diagnostics::print), or under JsonStderr as one "warning"
// event each, with the same folding of repeated categories: after `perCategory` of one
// category, one event {"event":"warning","category":...,"folded":N}.
void printDiagnostics(const Diagnostics& diagnostics, size_t first = 0, size_t perCategory = 5);

// One diagnostic as a JSON event.
Json diagnosticEvent(const Diagnostic& d);

}  // namespace illum
