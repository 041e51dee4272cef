// Timing helpers shared by the bench tools (not part of ctest).
#pragma once

#include <algorithm>
#include <chrono>
#include <vector>

namespace illum::bench {

// Seconds on a monotonic clock.
inline double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The median of the runs (the upper one for an even count).
inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace illum::bench
