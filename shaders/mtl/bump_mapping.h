// Bump (height) maps and tangent-space normal maps (obj-mtl-spec.md §2.9, §4.4, §5 item 51).
// Header-only; the renderer supplies the filtered height derivatives (Textures::lookupScalar).
#pragma once

#include "core/math.h"

namespace illum::mtl {

// Surface derivatives of one triangle with respect to its texture coordinates.
struct TangentFrame {
  Vec3f dPdu, dPdv;
  bool fromUv = true;  // false: the uvs were degenerate and a fallback frame around Ng was used
};

// dP/du, dP/dv from positions and uvs (the per-triangle basis MikkTSpace starts from). With
// degenerate uvs (zero uv area, or no uvs) an arbitrary orthonormal frame around the geometric
// normal is returned so shading still works (normal maps then rotate about an arbitrary axis).
inline TangentFrame triangleTangentFrame(const Vec3f& p0, const Vec3f& p1, const Vec3f& p2,
                                         Vec2f uv0, Vec2f uv1, Vec2f uv2) {
  const Vec3f e1 = p1 - p0, e2 = p2 - p0;
  const float du1 = uv1.x - uv0.x, dv1 = uv1.y - uv0.y;
  const float du2 = uv2.x - uv0.x, dv2 = uv2.y - uv0.y;
  const float det = du1 * dv2 - du2 * dv1;
  const Vec3f ng = cross(e1, e2);
  const float scale = std::max(std::fabs(du1) + std::fabs(dv1), std::fabs(du2) + std::fabs(dv2));
  if (!(std::fabs(det) > 1e-12f * scale * scale) || lengthSquared(ng) == 0.0f) {
    Vec3f n = lengthSquared(ng) > 0 ? normalize(ng) : Vec3f(0, 0, 1);
    Frame f(n);
    return {f.s, f.t, false};
  }
  const float inv = 1.0f / det;
  return {(e1 * dv2 - e2 * dv1) * inv, (e2 * du1 - e1 * du2) * inv, true};
}

// Bump mapping as a virtual displacement P' = P + h·N (spec §2.9), h in object-space units,
// h = bm·value: N' = normalize(cross(dPdu + dhdu·N, dPdv + dhdv·N)), oriented like N (the term
// h·dN/du is neglected, as pbrt does for flat triangles). With zero height derivatives (in
// particular `-bm 0`) N is returned bit for bit.
inline Vec3f bumpedNormal(const Vec3f& N, const Vec3f& dPdu, const Vec3f& dPdv, float dhdu,
                          float dhdv) {
  if (dhdu == 0.0f && dhdv == 0.0f) return N;
  Vec3f n = cross(dPdu + N * dhdu, dPdv + N * dhdv);
  float len2 = lengthSquared(n);
  if (!(len2 > 0.0f) || !std::isfinite(len2)) return N;
  n = n / std::sqrt(len2);
  return dot(n, N) < 0.0f ? -n : n;
}

// Keeps a shading normal in the geometric hemisphere (spec §2.9 RI: prevent flipping): if it
// points below, it is pushed just above the tangent plane of Ng.
inline Vec3f clampToHemisphere(const Vec3f& n, const Vec3f& ng) {
  float c = dot(n, ng);
  if (c > 1e-4f) return n;
  return normalize(n + ng * (1e-4f - c));
}

// Tangent-space normal map texel (raw, no colour transform) → unit vector: n = 2c − 1, +Y green
// (OpenGL convention, matches OBJ's v-up; spec §4.4). flipGreen reads DirectX-style maps.
inline Vec3f decodeNormalTexel(const Vec3f& c, bool flipGreen = false) {
  Vec3f n(2.0f * c.x - 1.0f, 2.0f * c.y - 1.0f, 2.0f * c.z - 1.0f);
  if (flipGreen) n.y = -n.y;
  float len2 = lengthSquared(n);
  return len2 > 0.0f ? n / std::sqrt(len2) : Vec3f(0, 0, 1);
}

// `-bm` on a normal map is a strength (Blender, spec §4.4): n' = normalize(lerp((0,0,1), n, s)).
// strength 1 returns n unchanged and 0 returns (0,0,1) exactly.
inline Vec3f normalMapStrength(const Vec3f& n, float strength) {
  if (strength == 1.0f) return n;
  Vec3f m = lerp(Vec3f(0, 0, 1), n, strength);
  float len2 = lengthSquared(m);
  return len2 > 0.0f ? m / std::sqrt(len2) : Vec3f(0, 0, 1);
}

// Tangent-space n → world shading normal in the MikkTSpace manner: the tangent is dP/du
// Gram-Schmidt-orthogonalised against the (interpolated) normal N, the bitangent is
// sign·cross(N, T) with the sign of the uv handedness. A flat texel (n = (0,0,z>0)) returns N
// itself, exactly.
inline Vec3f applyNormalMap(const Vec3f& N, const Vec3f& dPdu, const Vec3f& dPdv,
                            const Vec3f& nTangent) {
  if (nTangent.x == 0.0f && nTangent.y == 0.0f && nTangent.z > 0.0f) return N;
  Vec3f t = dPdu - N * dot(N, dPdu);
  if (!(lengthSquared(t) > 1e-20f)) t = Frame(N).s;
  t = normalize(t);
  Vec3f b = cross(N, t);
  if (dot(b, dPdv) < 0.0f) b = -b;  // mirrored uvs
  Vec3f n = t * nTangent.x + b * nTangent.y + N * nTangent.z;
  float len2 = lengthSquared(n);
  return len2 > 0.0f ? n / std::sqrt(len2) : N;
}

}  // namespace illum::mtl
