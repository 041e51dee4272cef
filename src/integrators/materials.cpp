#include "integrators/materials.h"

namespace illum {

MtlInputs mtlInputsOf(const MtlMaterial& m) {
  MtlInputs in;
  auto color = [](const std::optional<ColorValue>& c, bool& has, Vec3f& out) {
    if (c) {
      has = true;
      out = c->rgb;
    }
  };
  color(m.Ka, in.hasKa, in.Ka);
  color(m.Kd, in.hasKd, in.Kd);
  color(m.Ks, in.hasKs, in.Ks);
  color(m.Ke, in.hasKe, in.Ke);
  color(m.Tf, in.hasTf, in.Tf);
  if (m.illum) {
    in.hasIllum = true;
    in.illum = *m.illum;
  }
  if (m.Ns) {
    in.hasNs = true;
    in.Ns = *m.Ns;
  }
  if (m.Ni) {
    in.hasNi = true;
    in.Ni = *m.Ni;
  }
  if (m.d) {
    in.hasD = true;
    in.d = *m.d;
  }
  in.dHalo = m.dHalo;
  if (m.Tr) {
    in.hasTr = true;
    in.Tr = *m.Tr;
  }
  in.hasMapKd = m.map_Kd.has_value();
  in.hasMapD = m.map_d.has_value();
  in.hasMapTr = m.map_Tr.has_value();
  auto scalar = [](const std::optional<float>& v, bool& has, float& out) {
    if (v) {
      has = true;
      out = *v;
    }
  };
  scalar(m.Pr, in.hasPr, in.Pr);
  scalar(m.Pm, in.hasPm, in.Pm);
  scalar(m.Ps, in.hasPs, in.Ps);
  scalar(m.Pc, in.hasPc, in.Pc);
  scalar(m.Pcr, in.hasPcr, in.Pcr);
  scalar(m.aniso, in.hasAniso, in.aniso);
  scalar(m.anisor, in.hasAnisor, in.anisor);
  in.hasMapPr = m.map_Pr.has_value();
  in.hasMapPm = m.map_Pm.has_value();
  in.hasMapPs = m.map_Ps.has_value();
  in.hasMapRMA = m.map_RMA.has_value();
  in.hasMapORM = m.map_ORM.has_value();
  in.hasMapKs = m.map_Ks.has_value();
  in.hasMapNs = m.map_Ns.has_value();
  in.hasMapKe = m.map_Ke.has_value();
  in.hasBump = m.bump.has_value();
  in.hasNorm = m.norm.has_value();
  in.hasRefl = m.reflSphere.has_value();
  for (const auto& face : m.reflCube) in.hasRefl |= face.has_value();
  return in;
}

std::vector<MaterialParams> shadingMaterials(
    const std::vector<MaterialInterpretation>& interpretations, const SceneTextures* textures) {
  std::vector<MaterialParams> params;
  params.reserve(interpretations.size());
  for (size_t i = 0; i < interpretations.size(); ++i) {
    MaterialParams p = interpretations[i].params;
    if (textures) {
      p.reflectionMap = textures->reflectionOf(uint32_t(i));
      p.dissolveMapped = textures->maps(uint32_t(i)).d >= 0;
    }
    params.push_back(p);
  }
  return params;
}

}  // namespace illum
