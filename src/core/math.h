// Small vector maths used everywhere (shaders/ included). Header-only, no dependencies.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace illum {

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kInvPi = 0.31830988618379067154f;
inline constexpr float kInv2Pi = 0.15915494309189533577f;
inline constexpr float kInv4Pi = 0.07957747154594766788f;

struct Vec2f {
  float x = 0, y = 0;
  constexpr Vec2f() = default;
  constexpr Vec2f(float x_, float y_) : x(x_), y(y_) {}
  constexpr float operator[](int i) const { return i == 0 ? x : y; }
};

struct Vec3f {
  float x = 0, y = 0, z = 0;
  constexpr Vec3f() = default;
  constexpr explicit Vec3f(float s) : x(s), y(s), z(s) {}
  constexpr Vec3f(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}
  constexpr float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr Vec3f operator-() const { return {-x, -y, -z}; }
  constexpr Vec3f& operator+=(const Vec3f& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
  constexpr Vec3f& operator-=(const Vec3f& o) {
    x -= o.x;
    y -= o.y;
    z -= o.z;
    return *this;
  }
  constexpr Vec3f& operator*=(const Vec3f& o) {
    x *= o.x;
    y *= o.y;
    z *= o.z;
    return *this;
  }
  constexpr Vec3f& operator*=(float s) {
    x *= s;
    y *= s;
    z *= s;
    return *this;
  }
  constexpr Vec3f& operator/=(float s) { return *this *= (1.0f / s); }
  constexpr bool operator==(const Vec3f&) const = default;
};

constexpr Vec2f operator+(Vec2f a, Vec2f b) { return {a.x + b.x, a.y + b.y}; }
constexpr Vec2f operator-(Vec2f a, Vec2f b) { return {a.x - b.x, a.y - b.y}; }
constexpr Vec2f operator*(Vec2f a, float s) { return {a.x * s, a.y * s}; }
constexpr Vec2f operator*(float s, Vec2f a) { return {a.x * s, a.y * s}; }

constexpr Vec3f operator+(Vec3f a, const Vec3f& b) { return a += b; }
constexpr Vec3f operator-(Vec3f a, const Vec3f& b) { return a -= b; }
constexpr Vec3f operator*(Vec3f a, const Vec3f& b) { return a *= b; }
constexpr Vec3f operator*(Vec3f a, float s) { return a *= s; }
constexpr Vec3f operator*(float s, Vec3f a) { return a *= s; }
constexpr Vec3f operator/(Vec3f a, float s) { return a /= s; }
constexpr Vec3f operator/(const Vec3f& a, const Vec3f& b) {
  return {a.x / b.x, a.y / b.y, a.z / b.z};
}

constexpr float dot(const Vec3f& a, const Vec3f& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
// The mirror image of w about the unit normal n (both pointing away from the surface).
inline Vec3f reflect(const Vec3f& w, const Vec3f& n) { return n * (2 * dot(w, n)) - w; }
// The same about +Z, the normal of a local shading frame, written out: it is exact and keeps the
// sign of a zero component (reflect(w, {0, 0, 1}) would turn -0 into +0).
inline Vec3f reflect(const Vec3f& w) { return {-w.x, -w.y, w.z}; }
constexpr Vec3f cross(const Vec3f& a, const Vec3f& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(const Vec3f& a) { return std::sqrt(dot(a, a)); }
constexpr float lengthSquared(const Vec3f& a) { return dot(a, a); }
inline Vec3f normalize(const Vec3f& a) {
  float l = length(a);
  return l > 0 ? a * (1.0f / l) : Vec3f(0.0f);
}
inline Vec3f min(const Vec3f& a, const Vec3f& b) {
  return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)};
}
inline Vec3f max(const Vec3f& a, const Vec3f& b) {
  return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)};
}
inline Vec3f abs(const Vec3f& a) { return {std::fabs(a.x), std::fabs(a.y), std::fabs(a.z)}; }
constexpr float maxComponent(const Vec3f& a) { return std::max(a.x, std::max(a.y, a.z)); }
constexpr float minComponent(const Vec3f& a) { return std::min(a.x, std::min(a.y, a.z)); }
constexpr float average(const Vec3f& a) { return (a.x + a.y + a.z) * (1.0f / 3.0f); }
// Rec.709 / sRGB-primaries luminance (the working space, DESIGN.md §5).
constexpr float luminance(const Vec3f& c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }
inline bool isFinite(const Vec3f& a) {
  return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}
constexpr bool isBlack(const Vec3f& a) { return a.x == 0 && a.y == 0 && a.z == 0; }
inline float clamp01(float v) { return std::min(std::max(v, 0.0f), 1.0f); }
inline Vec3f lerp(const Vec3f& a, const Vec3f& b, float t) { return a * (1 - t) + b * t; }
inline float safeSqrt(float v) { return std::sqrt(std::max(v, 0.0f)); }
constexpr float sqr(float v) { return v * v; }

struct Bounds3f {
  Vec3f lo{INFINITY, INFINITY, INFINITY};
  Vec3f hi{-INFINITY, -INFINITY, -INFINITY};
  void extend(const Vec3f& p) {
    lo = min(lo, p);
    hi = max(hi, p);
  }
  void extend(const Bounds3f& b) {
    lo = min(lo, b.lo);
    hi = max(hi, b.hi);
  }
  bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  Vec3f center() const { return (lo + hi) * 0.5f; }
  Vec3f diagonal() const { return hi - lo; }
};

// Orthonormal basis around a unit normal (Duff et al. 2017, "Building an Orthonormal Basis,
// Revisited"): continuous everywhere except at the antipode, branch-free.
struct Frame {
  Vec3f s, t, n;
  Frame() = default;
  explicit Frame(const Vec3f& normal) : n(normal) {
    float sign = std::copysign(1.0f, n.z);
    float a = -1.0f / (sign + n.z);
    float b = n.x * n.y * a;
    s = {1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x};
    t = {b, sign + n.y * n.y * a, -n.y};
  }
  Vec3f toLocal(const Vec3f& v) const { return {dot(v, s), dot(v, t), dot(v, n)}; }
  Vec3f toWorld(const Vec3f& v) const { return s * v.x + t * v.y + n * v.z; }
};

}  // namespace illum
