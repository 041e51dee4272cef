// Lossless record of an MTL library (obj-mtl-spec.md §2, §4). Parsing keeps everything, even
// what is not shaded yet; shaders/mtl interprets it.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/math.h"
#include "scene/obj_data.h"

namespace illum {

// `K r [g b]`, `K spectral file.rfl [factor]`, `K xyz x [y z]` (§2.2). `rgb` always holds the
// value in the linear working space (Rec.709 primaries, D65): spectral and xyz are converted at
// load time as §3 says.
struct ColorValue {
  enum class Form { Rgb, Spectral, Xyz };
  Form form = Form::Rgb;
  Vec3f rgb{0.0f};
  Vec3f written{0.0f};       // the numbers as written (rgb or xyz), for `illum info`
  std::string spectralFile;  // as written
  std::string spectralPath;  // resolved, empty if not found
  float factor = 1.0f;
  SourceLoc loc;
};

// Texture options of §2.7 (and -colorspace of §4.9). Every field keeps the spec default when
// the option was not given; `given` bits say which were.
struct TextureOptions {
  bool blendu = true;
  bool blendv = true;
  float bumpMultiplier = 1.0f;  // -bm
  float boost = 0.0f;
  bool colorCorrection = false;  // -cc
  bool clamp = false;
  char imfchan = 0;  // 'r','g','b','m','l','z'; 0 = not given (slot default applies)
  float mmBase = 0.0f, mmGain = 1.0f;
  Vec3f offset{0.0f, 0.0f, 0.0f};      // -o
  Vec3f scale{1.0f, 1.0f, 1.0f};       // -s
  Vec3f turbulence{0.0f, 0.0f, 0.0f};  // -t
  int texres = 0;                      // 0 = not given
  std::string type;                    // refl -type
  std::string colorspace;              // -colorspace
  std::vector<std::string> given;      // option names in the order they were written
};

struct TextureMap {
  std::string keyword;       // statement as written, e.g. "map_Bump"
  std::string file;          // file name as written (quotes stripped, '\' -> '/')
  std::string resolvedPath;  // after asset search (DESIGN.md §3); empty = not found
  TextureOptions options;
  SourceLoc loc;
};

struct MtlMaterial {
  std::string name;
  SourceLoc loc;  // the newmtl line

  std::optional<ColorValue> Ka, Kd, Ks, Tf, Ke;
  std::optional<float> illum;  // as written (float accepted); interpretation in shaders/mtl
  std::optional<float> d;
  bool dHalo = false;
  std::optional<float> Tr;
  std::optional<float> Ns;
  std::optional<float> Ni;
  std::optional<float> sharpness;
  bool mapAat = false;

  // Classic maps (§2.6-2.10). Aliases land in the canonical slot (last statement wins).
  std::optional<TextureMap> map_Ka, map_Kd, map_Ks, map_Ke, map_Ns, map_d, decal, disp, bump, norm;
  std::optional<TextureMap> reflSphere;
  // cube faces in the order top, bottom, front, back, left, right
  std::array<std::optional<TextureMap>, 6> reflCube;

  // PBR extension (§4.5)
  std::optional<float> Pr, Pm, Ps, Pc, Pcr, aniso, anisor;
  std::optional<TextureMap> map_Pr, map_Pm, map_Ps, map_RMA, map_ORM;
  // `map_Tr` (added, §4.8): stored as written; the interpretation layer decides whether it is
  // inverted like Tr (default) and only uses it when there is no map_d.
  std::optional<TextureMap> map_Tr;

  // Statements recognised but not used for shading (kept for `illum info`), and unknown ones.
  std::vector<RawStatement> otherStatements;
};

struct MtlLibrary {
  std::string path;  // as opened
  std::vector<MtlMaterial> materials;
};

}  // namespace illum
