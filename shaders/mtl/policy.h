// The interpretation policies (DESIGN.md §4): how an MTL record becomes shading.
//   physical  the default: the illum table of illum_table.h, and the metal/rough model of
//             principled.h for materials with PBR extension keys or maps;
//   classic   the 1995 Wavefront equations as the spec writes them, in a Whitted-style
//             renderer (src/integrators/classic.cpp); not energy conserving;
//   blender   what Blender 3.4's OBJ importer makes of the file (a Principled BSDF),
//             rendered with the metal/rough model.
// The policy's name is written to every EXR as `illum/policy`.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace illum {

enum class Policy : uint8_t { Physical, Classic, Blender };

inline constexpr Policy kDefaultPolicy = Policy::Physical;

constexpr const char* policyName(Policy p) {
  switch (p) {
    case Policy::Physical:
      return "physical";
    case Policy::Classic:
      return "classic";
    case Policy::Blender:
      return "blender";
  }
  return "physical";
}

inline std::optional<Policy> parsePolicy(std::string_view name) {
  for (Policy p : {Policy::Physical, Policy::Classic, Policy::Blender})
    if (name == policyName(p)) return p;
  return std::nullopt;
}

}  // namespace illum
