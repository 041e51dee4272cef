#include "lookdev/material_library.h"

#include <fmt/format.h>

#include <fstream>
#include <sstream>

#include "scene/mtl_parser.h"
#include "scene/text_encoding.h"

namespace illum {

namespace {

std::string readText(const std::filesystem::path& path) {
  // Only regular files: a FIFO would block until someone writes to it, /dev/zero never ends,
  // and a folder reads as empty (README, Security).
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw LoadError(
        fmt::format("cannot read material library '{}': {}", path.string(),
                    std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LoadError(fmt::format("cannot read material library '{}'", path.string()));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::string line;
  std::istringstream in(text);
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

std::string number(float v) { return fmt::format("{:.3g}", v); }

std::string color(const ColorValue& c) {
  const Vec3f v = c.rgb;
  if (v.x == v.y && v.y == v.z) return number(v.x);
  return fmt::format("{} {} {}", number(v.x), number(v.y), number(v.z));
}

}  // namespace

const MtlMaterial* MaterialLibrary::find(const std::string& name) const {
  for (const MtlMaterial& m : library.materials)
    if (m.name == name) return &m;
  return nullptr;
}

std::string MaterialLibrary::names() const {
  std::string list;
  for (const MtlMaterial& m : library.materials)
    list += (list.empty() ? "" : ", ") + excerpt(m.name);
  return list.empty() ? "none" : list;
}

MtlMaterial MaterialLibrary::parseEdited(size_t material, const std::string& block,
                                         Diagnostics& diagnostics) const {
  MtlLibrary lib = parseMtlText(block, path.string(), diagnostics,
                                material < blockLines.size() ? blockLines[material] : 1);
  lib.path = path.string();  // textures relative to the real file
  resolveMtlAssets(lib, options, diagnostics);
  if (lib.materials.empty()) return {};
  return lib.materials.front();
}

MaterialLibrary loadMaterialLibrary(const std::filesystem::path& path, const LoadOptions& options,
                                    Diagnostics& diagnostics) {
  MaterialLibrary out;
  out.path = path;
  out.options = options;
  const std::string text = readText(path);
  // Read as bytes, a UTF-16/32 library has no statement and would "define no material".
  if (const std::string wide = wideEncodingOfText(std::string_view(text).substr(0, 64));
      !wide.empty())
    throw LoadError(
        fmt::format("'{}' is {}", quotedPath(path.string()), wideEncodingAdvice(wide, "MTL")));
  out.library = parseMtlText(text, path.string(), diagnostics);
  out.library.path = path.string();
  resolveMtlAssets(out.library, options, diagnostics);
  // Each material's lines: from its newmtl to the line before the next one.
  const std::vector<std::string> lines = splitLines(text);
  const auto& ms = out.library.materials;
  for (size_t i = 0; i < ms.size(); ++i) {
    const size_t from = ms[i].loc.line > 0 ? ms[i].loc.line - 1 : 0;
    const size_t to =
        i + 1 < ms.size() && ms[i + 1].loc.line > 0 ? ms[i + 1].loc.line - 1 : lines.size();
    std::string block;
    for (size_t l = from; l < std::min(to, lines.size()); ++l) block += lines[l] + '\n';
    out.blocks.push_back(std::move(block));
    out.blockLines.push_back(uint32_t(from + 1));
  }
  return out;
}

std::string materialIllumLabel(const MtlMaterial& m) {
  const bool pbr = m.Pr || m.Pm || m.Ps || m.Pc || m.map_Pr || m.map_Pm || m.map_RMA || m.map_ORM;
  std::string s = m.illum ? fmt::format("illum {}", number(*m.illum)) : "illum (none)";
  if (pbr) s += ", PBR";
  return s;
}

std::string materialKeyValues(const MtlMaterial& m, size_t maxChars) {
  std::vector<std::string> parts;
  if (m.Kd) parts.push_back("Kd " + color(*m.Kd));
  if (m.map_Kd)
    parts.push_back("map_Kd " + std::filesystem::path(m.map_Kd->file).filename().string());
  if (m.Ks) parts.push_back("Ks " + color(*m.Ks));
  if (m.Ns) parts.push_back("Ns " + number(*m.Ns));
  if (m.Pr) parts.push_back("Pr " + number(*m.Pr));
  if (m.Pm) parts.push_back("Pm " + number(*m.Pm));
  if (m.Ni) parts.push_back("Ni " + number(*m.Ni));
  if (m.d) parts.push_back("d " + number(*m.d));
  if (m.Ke) parts.push_back("Ke " + color(*m.Ke));
  if (m.Tf) parts.push_back("Tf " + color(*m.Tf));
  if (m.bump) parts.push_back("bump");
  if (m.norm) parts.push_back("norm");
  std::string s;
  for (const std::string& p : parts) {
    const std::string next = s.empty() ? p : s + "  " + p;
    if (next.size() > maxChars) {
      if (s.size() + 4 <= maxChars) s += " ...";
      break;
    }
    s = next;
  }
  return s;
}

}  // namespace illum
