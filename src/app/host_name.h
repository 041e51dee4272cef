// This machine's name, as recorded in EXR metadata (illum/host) so that the parts of a farm
// render say where they ran.
#pragma once

#include <unistd.h>

#include <string>

namespace illum {

inline std::string hostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0 || !name[0]) return "unknown";
  return name;
}

}  // namespace illum
