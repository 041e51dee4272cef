#include "app/shorthands.h"

#include <fmt/format.h>

#include <charconv>

namespace illum {

bool parseResolution(const std::string& res, int& w, int& h) {
  const size_t x = res.find_first_of("xX");
  auto number = [&](size_t from, size_t to, int& out) {
    const char* first = res.data() + from;
    const char* last = res.data() + to;
    auto [end, ec] = std::from_chars(first, last, out);
    return first != last && ec == std::errc() && end == last && out >= 1 && out <= 32768;
  };
  return x != std::string::npos && number(0, x, w) && number(x + 1, res.size(), h);
}

bool appendShorthands(const Shorthands& o, std::vector<std::string>& sets, std::string& error) {
  if (o.spp) sets.push_back(fmt::format("render.spp={}", o.spp));
  if (!o.policy.empty()) sets.push_back(fmt::format("render.policy=\"{}\"", o.policy));
  if (o.seed >= 0) sets.push_back(fmt::format("render.seed={}", o.seed));
  if (o.threads >= 0) sets.push_back(fmt::format("render.threads={}", o.threads));
  if (o.maxDepth) sets.push_back(fmt::format("render.max_depth={}", o.maxDepth));
  if (!o.sampler.empty()) sets.push_back("render.sampler=" + o.sampler);
  if (!o.up.empty()) sets.push_back("camera.up=\"" + o.up + "\"");
  if (!o.view.empty()) sets.push_back("camera.view=\"" + o.view + "\"");
  if (!o.res.empty()) {
    int w = 0, h = 0;
    if (!parseResolution(o.res, w, h)) {
      error = "--res expects WxH with W and H in 1-32768, e.g. 640x480, not '" + o.res + "'";
      return false;
    }
    sets.push_back(fmt::format("render.width={}", w));
    sets.push_back(fmt::format("render.height={}", h));
  }
  return true;
}

}  // namespace illum
