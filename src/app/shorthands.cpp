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

namespace {
// The key of a --set assignment ("render.spp" of "render.spp=64"), blanks trimmed.
std::string assignedKey(const std::string& assignment) {
  std::string key = assignment.substr(0, assignment.find('='));
  const size_t first = key.find_first_not_of(" \t"), last = key.find_last_not_of(" \t");
  return first == std::string::npos ? std::string() : key.substr(first, last - first + 1);
}
}  // namespace

bool appendShorthands(const Shorthands& o, std::vector<std::string>& sets, std::string& error) {
  const size_t given = sets.size();  // the user's --set assignments
  // A shorthand and a --set of the same key: the shorthand, applied last, would hide the
  // other's value, a mistake in it included ("--set render.spp=two --spp 4" rendered).
  auto add = [&](const char* flag, const std::string& key, const std::string& value) {
    for (size_t i = 0; i < given; ++i)
      if (assignedKey(sets[i]) == key) {
        error = fmt::format("{} and --set {} both set {}: give one", flag, sets[i], key);
        return false;
      }
    sets.push_back(key + "=" + value);
    return true;
  };
  if (o.spp && !add("--spp", "render.spp", std::to_string(o.spp))) return false;
  if (!o.policy.empty() && !add("--policy", "render.policy", "\"" + o.policy + "\"")) return false;
  if (o.seed >= 0 && !add("--seed", "render.seed", std::to_string(o.seed))) return false;
  if (o.threads >= 0 && !add("--threads", "render.threads", std::to_string(o.threads)))
    return false;
  if (o.maxDepth && !add("--max-depth", "render.max_depth", std::to_string(o.maxDepth)))
    return false;
  if (!o.sampler.empty() && !add("--sampler", "render.sampler", o.sampler)) return false;
  if (!o.up.empty() && !add("--up", "camera.up", "\"" + o.up + "\"")) return false;
  if (!o.view.empty() && !add("--view", "camera.view", "\"" + o.view + "\"")) return false;
  if (!o.res.empty()) {
    int w = 0, h = 0;
    if (!parseResolution(o.res, w, h)) {
      error = "--res expects WxH with W and H in 1-32768, e.g. 640x480, not '" + o.res + "'";
      return false;
    }
    if (!add("--res", "render.width", std::to_string(w)) ||
        !add("--res", "render.height", std::to_string(h)))
      return false;
  }
  return true;
}

}  // namespace illum
