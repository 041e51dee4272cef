// The render options that are shorthands for --set keys (--spp, --res, ...), shared by
// `illum render` and `illum farm slurm`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace illum {

struct Shorthands {
  int spp = 0, threads = -1, maxDepth = 0;
  int64_t seed = -1;
  std::string res, sampler, policy;
  std::string up, view;  // --up, --view (camera.up, camera.view)
};

// "WxH" with W and H in 1-32768: digits only, each part checked for range (sscanf's %d
// overflowed silently: a width of 99999999999 became 1215752191).
bool parseResolution(const std::string& res, int& w, int& h);

// Appends the shorthands' --set values; false (with a message) on a bad --res.
bool appendShorthands(const Shorthands& o, std::vector<std::string>& sets, std::string& error);

}  // namespace illum
