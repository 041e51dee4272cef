// A BSDF at one shading point: a fixed-size set of weighted lobes, selected by a switch (no
// virtual calls, no allocation per hit; DESIGN.md §1). Directions given to eval/sample are in
// world space; the shading frame and the geometric normal guard against light leaking through
// the surface when the shading normal differs from the geometric one.
#pragma once

#include <cstdint>

#include "lobes/lambert.h"
#include "lobes/microfacet_reflection.h"
#include "lobes/mirror.h"

namespace illum {

enum class LobeKind : uint8_t { Lambert, Microfacet, Mirror };

struct Lobe {
  LobeKind kind = LobeKind::Lambert;
  microfacet_reflection::Fresnel fresnel = microfacet_reflection::Fresnel::One;
  Vec3f weight{0.0f};  // albedo-like scale (Kd, Ks, ...)
  Vec3f f0{0.0f};      // Schlick normal-incidence reflectance
  float alpha = 1.0f;  // GGX roughness
};

// Below this GGX alpha the lobe is treated as an exact mirror (DESIGN.md §4).
inline constexpr float kMirrorAlpha = 1e-3f;

struct BsdfSample {
  Vec3f wi;       // world space
  Vec3f weight;   // f * |cos| / pdf, all lobes and selection included
  float pdf = 0;  // combined solid-angle pdf (selection included); for delta: selection prob
  bool delta = false;
};

class Bsdf {
 public:
  static constexpr int kMaxLobes = 4;

  Bsdf() = default;
  // `shadingNormal` and `geometricNormal` must both face the outgoing direction's side.
  Bsdf(const Vec3f& shadingNormal, const Vec3f& geometricNormal)
      : frame_(shadingNormal), ng_(geometricNormal) {}

  void add(const Lobe& lobe) {
    if (count_ >= kMaxLobes || maxComponent(lobe.weight) <= 0) return;
    Lobe l = lobe;
    if (l.kind == LobeKind::Microfacet && l.alpha < kMirrorAlpha) l.kind = LobeKind::Mirror;
    lobes_[count_++] = l;
  }

  // Lobe selection probabilities proportional to each lobe's mean weight (times f0 mean for
  // Schlick lobes, which reflect at least f0).
  void finalize() {
    float total = 0;
    for (int i = 0; i < count_; ++i) {
      float w = average(lobes_[i].weight);
      if (lobes_[i].fresnel == microfacet_reflection::Fresnel::Schlick)
        w *= std::max(average(lobes_[i].f0), 0.1f);
      pick_[i] = std::max(w, 0.0f);
      total += pick_[i];
    }
    for (int i = 0; i < count_; ++i) pick_[i] = total > 0 ? pick_[i] / total : 0;
  }

  int lobeCount() const { return count_; }
  const Lobe& lobe(int i) const { return lobes_[i]; }
  bool hasNonDelta() const {
    for (int i = 0; i < count_; ++i)
      if (lobes_[i].kind != LobeKind::Mirror) return true;
    return false;
  }

  // f * |cos(wi, shading normal)| summed over the non-delta lobes, and the combined pdf.
  Vec3f eval(const Vec3f& woWorld, const Vec3f& wiWorld, float* pdfOut) const {
    if (pdfOut) *pdfOut = 0;
    if (dot(wiWorld, ng_) <= 0 || dot(woWorld, ng_) <= 0) return Vec3f(0.0f);
    Vec3f wo = frame_.toLocal(woWorld), wi = frame_.toLocal(wiWorld);
    Vec3f f(0.0f);
    float pdf = 0;
    for (int i = 0; i < count_; ++i) {
      const Lobe& l = lobes_[i];
      switch (l.kind) {
        case LobeKind::Lambert:
          f += l.weight * lambert::evalCos(wo, wi);
          pdf += pick_[i] * lambert::pdf(wo, wi);
          break;
        case LobeKind::Microfacet:
          f += l.weight * microfacet_reflection::evalCos(wo, wi, l.alpha, l.fresnel, l.f0);
          pdf += pick_[i] * microfacet_reflection::pdf(wo, wi, l.alpha);
          break;
        case LobeKind::Mirror:
          break;
      }
    }
    if (pdfOut) *pdfOut = pdf;
    return f;
  }

  bool sample(const Vec3f& woWorld, float uLobe, Vec2f u, BsdfSample& out) const {
    if (count_ == 0 || dot(woWorld, ng_) <= 0) return false;
    int chosen = count_ - 1;
    for (int i = 0; i < count_; ++i) {
      if (uLobe < pick_[i]) {
        chosen = i;
        break;
      }
      uLobe -= pick_[i];
    }
    if (pick_[chosen] <= 0) return false;
    const Lobe& l = lobes_[chosen];
    Vec3f wo = frame_.toLocal(woWorld);
    LobeSample s;
    bool ok = false;
    switch (l.kind) {
      case LobeKind::Lambert:
        ok = lambert::sample(wo, u, s);
        break;
      case LobeKind::Microfacet:
        ok = microfacet_reflection::sample(wo, u, l.alpha, l.fresnel, l.f0, s);
        break;
      case LobeKind::Mirror:
        ok = mirror::sample(wo, l.fresnel, l.f0, s);
        break;
    }
    if (!ok) return false;
    out.wi = frame_.toWorld(s.wi);
    if (dot(out.wi, ng_) <= 0) return false;
    if (s.delta) {
      out.delta = true;
      out.pdf = pick_[chosen];
      out.weight = l.weight * s.weight / pick_[chosen];
      return true;
    }
    out.delta = false;
    float pdf = 0;
    out.weight = eval(woWorld, out.wi, &pdf);
    if (!(pdf > 0)) return false;
    out.pdf = pdf;
    out.weight = out.weight / pdf;
    return true;
  }

 private:
  Lobe lobes_[kMaxLobes];
  float pick_[kMaxLobes] = {};
  int count_ = 0;
  Frame frame_;
  Vec3f ng_;
};

}  // namespace illum
