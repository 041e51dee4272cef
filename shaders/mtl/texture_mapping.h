// Texture-option maths of obj-mtl-spec.md §2.7/§2.8 (readings fixed in DESIGN.md §5 and spec §5
// items 39-50): uv' = s ⊙ uv + o, `-t` turbulence, `-clamp`, `-mm`, decal blend, default
// `-imfchan`. Header-only, depends on core/math.h only, so it is unit-testable without OIIO.
#pragma once

#include <cstdint>

#include "core/hash.h"
#include "core/math.h"

namespace illum::mtl {

// What a map drives; decides the colour-space class (colour vs data, DESIGN.md §5) and the
// default `-imfchan` (spec §5 item 39).
enum class TextureRole { Color, Scalar, Decal, Bump, Normal, Reflection };

inline bool isColorRole(TextureRole r) {
  return r == TextureRole::Color || r == TextureRole::Reflection;
}

// Spec §2.7: `l` for scalar and bump maps (and displacement, which is a scalar map), `m` for decal.
// Colour-type roles read RGB and have no channel selection; 0 means "not a scalar lookup".
inline char defaultImfchan(TextureRole r) {
  switch (r) {
    case TextureRole::Scalar:
    case TextureRole::Bump:
      return 'l';
    case TextureRole::Decal:
      return 'm';
    default:
      return 0;
  }
}

// An -imfchan no file can write: the image's alpha (`m`) where it has one, else its luminance
// (`l`), without the warning an explicit `-imfchan m` on an image without alpha gets. The
// loader asks for it for a map_d that names map_Kd's own file (spec §5 item 39).
inline constexpr char kAlphaIfPresent = 'A';
// Another: the image's alpha, or no map at all (the value it replaces stays) for an image
// without alpha, as Blender's Alpha socket reads an Image Texture's alpha output, which is 1
// then. The `blender` policy asks for it for map_d.
inline constexpr char kAlphaOrOne = 'O';

// uv' = s ⊙ uv + o, all three components (spec §5 item 41: the ecosystem form, not (uv − o)/s).
inline Vec3f scaleOffset(const Vec3f& uvw, const Vec3f& scale, const Vec3f& offset) {
  return scale * uvw + offset;
}

// ---------------------------------------------------------------------------------------------
// Perlin gradient noise (Perlin 2002, "Improving Noise": quintic fade, 12 cube-edge gradients),
// implemented here from the algorithm. Gradients come from an integer hash of the lattice point
// and a channel seed instead of a permutation table, so independent channels are free and the
// noise has no period. The gradient set is symmetric, so the noise has zero mean; it is exactly 0
// at every lattice point.
namespace detail {

inline float fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

// Dot product of the hashed cube-edge gradient with the offset (x, y, z).
inline float gradDot(uint32_t h, float x, float y, float z) {
  switch (h % 12u) {
    case 0:
      return x + y;
    case 1:
      return -x + y;
    case 2:
      return x - y;
    case 3:
      return -x - y;
    case 4:
      return x + z;
    case 5:
      return -x + z;
    case 6:
      return x - z;
    case 7:
      return -x - z;
    case 8:
      return y + z;
    case 9:
      return -y + z;
    case 10:
      return y - z;
    default:
      return -y - z;
  }
}

inline float lerpf(float a, float b, float t) { return a + t * (b - a); }

}  // namespace detail

// Signed gradient noise, roughly in [-1, 1]; `seed` selects an independent field.
inline float perlinNoise(const Vec3f& p, uint32_t seed = 0) {
  const float fx = std::floor(p.x), fy = std::floor(p.y), fz = std::floor(p.z);
  const int32_t ix = int32_t(fx), iy = int32_t(fy), iz = int32_t(fz);
  const float x = p.x - fx, y = p.y - fy, z = p.z - fz;
  auto g = [&](int32_t dx, int32_t dy, int32_t dz) {
    uint32_t h = hashValues(seed, uint32_t(ix + dx), uint32_t(iy + dy), uint32_t(iz + dz));
    return detail::gradDot(h, x - float(dx), y - float(dy), z - float(dz));
  };
  const float u = detail::fade(x), v = detail::fade(y), w = detail::fade(z);
  using detail::lerpf;
  float x00 = lerpf(g(0, 0, 0), g(1, 0, 0), u);
  float x10 = lerpf(g(0, 1, 0), g(1, 1, 0), u);
  float x01 = lerpf(g(0, 0, 1), g(1, 0, 1), u);
  float x11 = lerpf(g(0, 1, 1), g(1, 1, 1), u);
  return lerpf(lerpf(x00, x10, v), lerpf(x01, x11, v), w);
}

// Zero-mean turbulence for `-t` (spec §2.7 turbulence note, §5 item 47). Our fixed choice:
// kTurbulenceOctaves = 4 octaves, lacunarity 2, gain 1/2, of SIGNED noise (the classic |noise|
// sum is not zero-mean), normalised by the sum of the octave weights (1.875) so each channel
// stays roughly within [-1, 1]. Evaluated at the object-space position in object units (one
// noise cell per unit); the amplitude is in texture units, scaled per component by `-t`.
inline constexpr int kTurbulenceOctaves = 4;
inline constexpr float kTurbulenceLacunarity = 2.0f;

inline float turbulenceChannel(const Vec3f& p, uint32_t channel) {
  float sum = 0, amp = 1, freq = 1, norm = 0;
  for (int k = 0; k < kTurbulenceOctaves; ++k) {
    // A distinct seed per channel and octave keeps the channels (and octaves) independent.
    sum += amp * perlinNoise(p * freq, 0x7e3a91u + channel * 16u + uint32_t(k));
    norm += amp;
    amp *= 0.5f;
    freq *= kTurbulenceLacunarity;
  }
  return sum / norm;
}

inline Vec3f turbulence(const Vec3f& objectP) {
  return {turbulenceChannel(objectP, 0), turbulenceChannel(objectP, 1),
          turbulenceChannel(objectP, 2)};
}

// The full coordinate transform of a map: uv' = s ⊙ uv + o + t ⊙ turb(P). A zero `-t` component
// adds nothing (the noise is not even evaluated), so `-t 0 0 0` is exactly the identity.
inline Vec3f mapTexcoord(const Vec3f& uvw, const Vec3f& scale, const Vec3f& offset,
                         const Vec3f& turb, const Vec3f& objectP) {
  Vec3f r = scaleOffset(uvw, scale, offset);
  if (turb.x != 0) r.x += turb.x * turbulenceChannel(objectP, 0);
  if (turb.y != 0) r.y += turb.y * turbulenceChannel(objectP, 1);
  if (turb.z != 0) r.z += turb.z * turbulenceChannel(objectP, 2);
  return r;
}

// `-clamp on` (spec §2.7, §5 item 46): the map applies only inside the unit square. Images are
// 2-D, so only u and v are tested (w would matter for 3-D procedurals, which we do not have).
inline bool insideClampRegion(const Vec3f& uvw) {
  return uvw.x >= 0.0f && uvw.x <= 1.0f && uvw.y >= 0.0f && uvw.y <= 1.0f;
}

// `-mm base gain`: v' = base + gain·v (spec §5 item 40).
inline float remapValue(float v, float base, float gain) { return base + gain * v; }
inline Vec3f remapValue(const Vec3f& v, float base, float gain) { return Vec3f(base) + v * gain; }

// Decal (spec §2.8): K = map·δ + K·(1 − δ), δ clamped to [0,1] (§5 item 50).
inline Vec3f decalBlend(const Vec3f& mapColor, const Vec3f& K, float delta) {
  float d = clamp01(delta);
  return mapColor * d + K * (1.0f - d);
}

// Rec.709 luminance of raw channel values (`-imfchan l`, spec §2.7).
inline float rawLuminance(float r, float g, float b) {
  return 0.2126f * r + 0.7152f * g + 0.0722f * b;
}

// OIIO's t axis runs top to bottom, OBJ's v bottom to top (brief; DESIGN.md §5).
inline Vec2f uvToImageST(float u, float v) { return {u, 1.0f - v}; }

}  // namespace illum::mtl
