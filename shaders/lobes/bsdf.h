// A BSDF at one shading point: a fixed-size set of weighted lobes, selected by a switch (no
// virtual calls, no allocation per hit; DESIGN.md §1). Directions given to eval/sample are in
// world space; the shading frame and the geometric normal guard against light leaking through
// the surface when the shading normal differs from the geometric one.
#pragma once

#include <cstdint>
#include <new>
#include <type_traits>

#include "lobes/lambert.h"
#include "lobes/lobe_flags.h"
#include "lobes/microfacet_reflection.h"
#include "lobes/mirror.h"
#include "lobes/principled_sheen.h"
#include "lobes/principled_specular.h"
#include "lobes/smooth_dielectric.h"
#include "lobes/thin_dielectric.h"

namespace illum {

enum class LobeKind : uint8_t {
  Lambert,      // diffuse reflection
  Microfacet,   // GGX reflection (becomes Mirror below kMirrorAlpha)
  Mirror,       // delta reflection
  Dielectric,   // delta reflection + Snell refraction, Fresnel or constant split
  PassThrough,  // delta straight-through transmission (thin glass)
  // The metal/rough model (mtl/principled.h):
  GgxCompensated,  // anisotropic GGX, Schlick F0, Kulla-Conty multiple scattering
  Sheen,           // Charlie sheen (alpha holds its roughness)
};

enum class DielectricSplit : uint8_t { Fresnel, Constant };

struct Lobe {
  LobeKind kind = LobeKind::Lambert;
  microfacet_reflection::Fresnel fresnel = microfacet_reflection::Fresnel::One;
  Vec3f weight{0.0f};  // albedo-like scale (Kd, Ks, ...); for Dielectric the reflection tint
  Vec3f f0{0.0f};      // Schlick normal-incidence reflectance
  float alpha = 1.0f;  // GGX roughness (along the tangent for GgxCompensated)
  // GgxCompensated only.
  float alphaY = 1.0f;  // GGX roughness along the bitangent
  Vec3f msColor{0.0f};  // Kulla-Conty multiple-scattering colour, 0 = off
  // Dielectric only.
  DielectricSplit split = DielectricSplit::Fresnel;
  float eta = 1.0f;         // n(far side) / n(wo side)
  Vec3f transmit{1.0f};     // transmission tint (Tf on entry, 1 on exit)
  Vec3f energyScale{1.0f};  // energy rule factor applied to both branches of the split
  // What the lobe does (set from `kind` by Bsdf::finalize()) and what its rays see: the
  // builder may set TraceOff and ReflectionMapped.
  LobeFlags flags = LobeFlags::None;
  uint8_t tag = 0;  // the builder's own label (the MTL lobe role); lobes ignore it
};

// The scattering flags of each kind of lobe.
constexpr LobeFlags kindFlags(LobeKind kind) {
  switch (kind) {
    case LobeKind::Lambert:
      return LobeFlags::Reflection | LobeFlags::Diffuse;
    case LobeKind::Microfacet:
      return LobeFlags::Reflection | LobeFlags::Glossy;
    case LobeKind::Mirror:
      return LobeFlags::Reflection | LobeFlags::Specular;
    case LobeKind::Dielectric:
      return LobeFlags::Reflection | LobeFlags::Transmission | LobeFlags::Specular;
    case LobeKind::PassThrough:
      return LobeFlags::Transmission | LobeFlags::Specular | LobeFlags::StraightOn;
    case LobeKind::GgxCompensated:
    case LobeKind::Sheen:
      return LobeFlags::Reflection | LobeFlags::Glossy;
  }
  return LobeFlags::None;
}

// eval() of every non-delta lobe at once, split by what the lobes' rays can reach: the
// multiple-importance weights of a light must only count the lobes whose rays can hit it.
struct BsdfEval {
  Vec3f f{0.0f};        // f * |cos| of all non-delta lobes
  Vec3f fEnv{0.0f};     // ... of the lobes whose escaping rays see the environment
  float pdf = 0;        // combined pdf of sampling wi
  float pdfTraced = 0;  // part from lobes whose rays see scene geometry
  float pdfEnv = 0;     // part from lobes whose escaping rays see the environment
};

// Below this GGX alpha the lobe is treated as an exact mirror (DESIGN.md §4).
inline constexpr float kMirrorAlpha = 1e-3f;

struct BsdfSample {
  Vec3f wi;       // world space
  Vec3f weight;   // f * |cos| / pdf, all lobes and selection included
  float pdf = 0;  // combined solid-angle pdf (selection included); for delta: selection prob
  // The sampled lobe's flags, with exactly one of Reflection / Transmission: the side wi is on.
  LobeFlags flags = LobeFlags::None;
  float pdfTraced = 0, pdfEnv = 0;  // as in BsdfEval (non-delta samples)

  bool isDelta() const { return has(flags, LobeFlags::Specular); }
  bool isTransmission() const { return has(flags, LobeFlags::Transmission); }
  bool isStraightOn() const { return has(flags, LobeFlags::StraightOn); }
  bool isTraceOff() const { return has(flags, LobeFlags::TraceOff); }
  bool isReflectionMapped() const { return has(flags, LobeFlags::ReflectionMapped); }
};

class Bsdf {
 public:
  static constexpr int kMaxLobes = 4;

  Bsdf() = default;
  // `shadingNormal` and `geometricNormal` must both face the outgoing direction `wo`'s side.
  Bsdf(const Vec3f& shadingNormal, const Vec3f& geometricNormal, const Vec3f& wo)
      : frame_(shadingNormal), ng_(geometricNormal), woLocal_(frame_.toLocal(wo)) {}
  // With a tangent (anisotropic lobes): the frame's +X is `tangent` made orthogonal to the
  // shading normal; a tangent parallel to the normal falls back to the normal-only frame.
  Bsdf(const Vec3f& shadingNormal, const Vec3f& geometricNormal, const Vec3f& wo,
       const Vec3f& tangent)
      : frame_(shadingNormal), ng_(geometricNormal) {
    const Vec3f t = tangent - shadingNormal * dot(shadingNormal, tangent);
    if (lengthSquared(t) > 1e-12f) {
      frame_.s = normalize(t);
      frame_.t = cross(shadingNormal, frame_.s);
    }
    woLocal_ = frame_.toLocal(wo);
  }

  // Adds a lobe (copied); lobes that reflect nothing are dropped by finalize().
  void add(const Lobe& lobe) {
    if (count_ < kMaxLobes) ::new (static_cast<void*>(&slots_.lobe[count_++])) Lobe(lobe);
  }
  // Appends a lobe in place (no copy) and returns it for filling in.
  Lobe& append(LobeKind kind) {
    Lobe& l = *::new (
        static_cast<void*>(&slots_.lobe[count_ < kMaxLobes ? count_++ : kMaxLobes - 1])) Lobe();
    l.kind = kind;
    return l;
  }
  Lobe* lobes() { return slots_.lobe; }
  const Lobe* lobes() const { return slots_.lobe; }
  int lobeCount() const { return count_; }

  // Drops lobes that reflect nothing, turns near-zero-roughness microfacet lobes into mirrors,
  // and sets the lobe selection probabilities proportional to each lobe's mean weight at wo.
  void finalize() {
    int kept = 0;
    for (int i = 0; i < count_; ++i) {
      Lobe& l = slots_.lobe[i];
      bool empty = l.kind == LobeKind::Dielectric
                       ? maxComponent(l.weight) <= 0 && maxComponent(l.transmit) <= 0
                       : maxComponent(l.weight) <= 0;
      if (empty) continue;
      if (l.kind == LobeKind::Microfacet && l.alpha < kMirrorAlpha) l.kind = LobeKind::Mirror;
      if (l.kind == LobeKind::GgxCompensated && std::max(l.alpha, l.alphaY) < kMirrorAlpha) {
        l.kind = LobeKind::Mirror;
        l.fresnel = microfacet_reflection::Fresnel::Schlick;
      }
      const LobeFlags visibility = l.flags & (LobeFlags::TraceOff | LobeFlags::ReflectionMapped);
      l.flags = kindFlags(l.kind) | visibility;
      flags_ |= l.flags;
      if (kept != i) slots_.lobe[kept] = l;
      ++kept;
    }
    count_ = kept;
    float total = 0;
    for (int i = 0; i < count_; ++i) {
      pick_[i] = std::max(0.0f, meanWeight(slots_.lobe[i]));
      total += pick_[i];
    }
    for (int i = 0; i < count_; ++i) pick_[i] = total > 0 ? pick_[i] / total : 0;
  }

  // Lobe i's selection probability (after finalize()).
  float pick(int i) const { return pick_[i]; }

  // Union of the lobes' flags (after finalize()).
  LobeFlags flags() const { return flags_; }
  bool hasNonDelta() const { return isSmooth(flags_); }

  // f * |cos(wi, shading normal)| summed over the non-delta lobes, with the pdfs of BsdfEval.
  BsdfEval evalAll(const Vec3f& woWorld, const Vec3f& wiWorld) const {
    BsdfEval e;
    if (dot(wiWorld, ng_) <= 0 || dot(woWorld, ng_) <= 0) return e;
    Vec3f wo = frame_.toLocal(woWorld), wi = frame_.toLocal(wiWorld);
    for (int i = 0; i < count_; ++i) {
      const Lobe& l = slots_.lobe[i];
      Vec3f f(0.0f);
      float p = 0;
      switch (l.kind) {
        case LobeKind::Lambert:
          f = l.weight * lambert::evalCos(wo, wi);
          p = pick_[i] * lambert::pdf(wo, wi);
          break;
        case LobeKind::Microfacet:
          f = l.weight * microfacet_reflection::evalCos(wo, wi, l.alpha, l.fresnel, l.f0);
          p = pick_[i] * microfacet_reflection::pdf(wo, wi, l.alpha);
          break;
        case LobeKind::GgxCompensated: {
          const principled_specular::Params sp = specularParams(l);
          f = l.weight * principled_specular::evalCos(wo, wi, sp);
          p = pick_[i] * principled_specular::pdf(wo, wi, sp);
          break;
        }
        case LobeKind::Sheen:
          f = l.weight * principled_sheen::evalCos(wo, wi, l.alpha);
          p = pick_[i] * principled_sheen::pdf(wo, wi);
          break;
        default:
          continue;
      }
      e.f += f;
      e.pdf += p;
      if (!has(l.flags, LobeFlags::TraceOff)) e.pdfTraced += p;
      if (!has(l.flags, LobeFlags::ReflectionMapped)) {
        e.fEnv += f;
        e.pdfEnv += p;
      }
    }
    return e;
  }

  // f * |cos(wi, shading normal)| summed over the non-delta lobes; *pdfOut the combined pdf
  // of sampling wi; *pdfTracedOut the part of it from lobes whose rays see scene geometry.
  Vec3f eval(const Vec3f& woWorld, const Vec3f& wiWorld, float* pdfOut,
             float* pdfTracedOut = nullptr) const {
    BsdfEval e = evalAll(woWorld, wiWorld);
    if (pdfOut) *pdfOut = e.pdf;
    if (pdfTracedOut) *pdfTracedOut = e.pdfTraced;
    return e.f;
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
    const Lobe& l = slots_.lobe[chosen];
    Vec3f wo = frame_.toLocal(woWorld);
    LobeSample s;
    bool ok = false, transmitted = false;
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
      case LobeKind::GgxCompensated:
        ok = principled_specular::sample(wo, u, specularParams(l), s);
        break;
      case LobeKind::Sheen:
        ok = principled_sheen::sample(wo, u, l.alpha, s);
        break;
      case LobeKind::Dielectric: {
        // The remapped lobe-choice sample makes the reflect/refract choice.
        float uChoice = std::min(uLobe / pick_[chosen], 0x1.fffffep-1f);
        ok = dielectric::sample(wo, l.eta, split(l, wo), uChoice, s, &transmitted);
        break;
      }
      case LobeKind::PassThrough:
        ok = thin_dielectric::sample(wo, s);
        transmitted = true;
        break;
    }
    if (!ok) return false;
    out.wi = frame_.toWorld(s.wi);
    // The lobe's flags with the side actually sampled (a dielectric does either).
    const LobeFlags side = transmitted ? LobeFlags::Transmission : LobeFlags::Reflection;
    out.flags = (l.flags & ~(LobeFlags::Reflection | LobeFlags::Transmission)) | side;
    if (l.kind == LobeKind::PassThrough) out.wi = -woWorld;  // exactly straight on
    // The sampled side must agree with the geometric normal, or light would leak.
    if ((dot(out.wi, ng_) > 0) == transmitted) return false;
    if (s.delta) {
      out.pdf = pick_[chosen];
      out.pdfTraced = has(l.flags, LobeFlags::TraceOff) ? 0 : out.pdf;
      out.pdfEnv = has(l.flags, LobeFlags::ReflectionMapped) ? 0 : out.pdf;
      Vec3f w = l.kind == LobeKind::Dielectric ? s.weight : l.weight * s.weight;
      out.weight = w / pick_[chosen];
      return true;
    }
    BsdfEval e = evalAll(woWorld, out.wi);
    if (!(e.pdf > 0)) return false;
    out.pdf = e.pdf;
    out.pdfTraced = e.pdfTraced;
    out.pdfEnv = e.pdfEnv;
    out.weight = e.f / e.pdf;
    return true;
  }

  // Mean over channels of what the lobe reflects/transmits from wo (for lobe selection and
  // energy checks).
  float meanWeight(const Lobe& l) const {
    switch (l.kind) {
      case LobeKind::Dielectric: {
        dielectric::Split s = split(l, woLocal_);
        return average(s.reflectWeight) + average(s.transmitWeight);
      }
      case LobeKind::Microfacet:
      case LobeKind::Mirror:
        if (l.fresnel == microfacet_reflection::Fresnel::Schlick)
          return average(l.weight * fresnelSchlick(l.f0, std::max(woLocal_.z, 0.0f)));
        return average(l.weight);
      case LobeKind::GgxCompensated:
        return average(l.weight *
                       principled_specular::albedo(std::max(woLocal_.z, 0.0f), specularParams(l)));
      case LobeKind::Sheen:
        return average(l.weight) * energy::sheenAlbedo(std::max(woLocal_.z, 0.0f), l.alpha);
      default:
        return average(l.weight);
    }
  }

  static principled_specular::Params specularParams(const Lobe& l) {
    principled_specular::Params p;
    p.alpha = {l.alpha, l.alphaY};
    p.f0 = l.f0;
    p.msColor = l.msColor;
    return p;
  }

 private:
  static dielectric::Split split(const Lobe& l, const Vec3f& wo) {
    dielectric::Split s = l.split == DielectricSplit::Fresnel
                              ? dielectric::fresnelSplit(wo, l.eta, l.weight, l.transmit)
                              : dielectric::constantSplit(wo, l.eta, l.weight, l.transmit);
    s.reflectWeight *= l.energyScale;
    s.transmitWeight *= l.energyScale;
    return s;
  }

  // The lobes' storage: only [0, count_) is ever written or read, so the slots are not
  // initialised (a Bsdf is built at every hit, and initialising four Lobes was a 400-byte copy
  // from a template there). Lobe is trivially copyable, so copying the Bsdf copies them.
  union LobeSlots {
    LobeSlots() {}
    Lobe lobe[kMaxLobes];
  };
  static_assert(std::is_trivially_copyable_v<Lobe> && std::is_trivially_destructible_v<Lobe>);
  LobeSlots slots_;
  float pick_[kMaxLobes] = {};
  int count_ = 0;
  LobeFlags flags_ = LobeFlags::None;
  Frame frame_;
  Vec3f ng_;
  Vec3f woLocal_;
};

}  // namespace illum
