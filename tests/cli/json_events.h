// `--progress json` output in tests: every stderr line one event object.
#pragma once

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "core/json.h"

namespace illum::json_events {

// Every line of `text` as a JSON object with an "event"; fails the test on any other line.
inline std::vector<Json> jsonLines(const std::string& text) {
  std::vector<Json> events;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    Json e;
    EXPECT_EQ(Json::parse(line, e), "") << "not JSON: " << line;
    EXPECT_TRUE(e.isObject() && e.find("event")) << "not an event: " << line;
    events.push_back(e);
  }
  return events;
}

// The first event named `name`, or null.
inline const Json* firstEvent(const std::vector<Json>& events, const std::string& name) {
  for (const Json& e : events)
    if (e.find("event") && e.find("event")->string() == name) return &e;
  return nullptr;
}

// How many events are named `name`.
inline size_t countEvents(const std::vector<Json>& events, const std::string& name) {
  size_t n = 0;
  for (const Json& e : events) n += e.find("event") && e.find("event")->string() == name;
  return n;
}

}  // namespace illum::json_events
