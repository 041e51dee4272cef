#include "scene/supported_range.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

namespace illum {

namespace {
// The shortest digits that read back as the same float, in %g style: {:g}'s six digits print
// 1.0000001e12 as 1e+12, hiding why it is beyond the limit (and fmt's {} gives 1000000100000).
std::string shortest(float v) {
  if (std::isinf(v)) return v > 0 ? "+inf (beyond float's range)" : "-inf (beyond float's range)";
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::general);
  return std::string(buffer, end.ptr);
}
std::string point(const Vec3f& p) {
  return fmt::format("({}, {}, {})", shortest(p.x), shortest(p.y), shortest(p.z));
}
const char* kRange = "illum supports coordinates within ±1e12 scene units";
}  // namespace

std::string vertexOutOfRange(size_t number, const Vec3f& position) {
  return fmt::format("vertex {} at {} is out of range: {}; rescale the model", number,
                     point(position), kRange);
}

std::optional<std::string> checkGeometryRange(const std::vector<Vec3f>& positions) {
  for (const Vec3f& p : positions)
    if (!withinSupportedRange(p))
      return fmt::format("a vertex at {} is out of range: {}", point(p), kRange);
  return std::nullopt;
}

std::optional<std::string> checkPlacementRange(const Vec3f& cameraOrigin,
                                               const std::vector<LightDesc>& lights) {
  if (!withinSupportedRange(cameraOrigin))
    return fmt::format("the camera position {} is out of range: {}", point(cameraOrigin), kRange);
  for (const LightDesc& l : lights) {
    const bool quad = l.type == LightType::Quad;
    const Vec3f where = quad ? l.corner : l.position;
    bool ok = l.type == LightType::Directional || withinSupportedRange(where);
    if (quad) ok = ok && withinSupportedRange(l.corner + l.edge1 + l.edge2);
    if (l.type == LightType::Sphere) ok = ok && std::fabs(l.radius) <= kMaxSceneCoordinate;
    if (!ok)
      return fmt::format("light {} at {} is out of range: {}", l.index, point(where), kRange);
  }
  return std::nullopt;
}

}  // namespace illum
