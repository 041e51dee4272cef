// What the renderer and `illum info` know about a registered texture map. OpenImageIO-free: the
// illum executable sees these while the lookups themselves live in the imaging module
// (src/imaging/imaging_api.h).
#pragma once

#include <string>
#include <string_view>

#include "mtl/texture_mapping.h"
#include "scene/mtl_data.h"

namespace illum {

using mtl::TextureRole;

struct TextureAddOptions {
  std::string_view mtlFile;  // for "file:line: warning" messages (TextureMap::loc.line)
  bool highQuality = false;  // the material's `map_aat on`
};

// How one scene's maps are converted (the imaging module's createTextureSet).
struct TextureSetOptions {
  // Each .tx written uncompressed: its conversion takes about a third of the time (deflating
  // float tiles, which libtiff does on one thread, is most of it) for a file about 1.4 to 2.2
  // times as large. For `lookdev --watch`, where the artist waits for each saved texture. The
  // pixels are the same either way, so either file serves any later render.
  bool fastConversion = false;
};

// What `illum info` prints about a registered map.
struct TextureInfo {
  std::string keyword, file, resolvedPath;
  std::string txPath;
  std::string colorspace;  // source colour space converted from, "Raw" for data
  TextureRole role = TextureRole::Color;
  char imfchan = 0;  // effective channel for scalar roles (after fallbacks), 0 for RGB roles
  int width = 0, height = 0, channels = 0;
  TextureOptions options;
  bool converted = false;  // this process wrote txPath (it was not in the cache before)
};

}  // namespace illum
