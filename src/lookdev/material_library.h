// The MTL library a lookdev session shows (issue #10): read on its own (no OBJ), textures
// found relative to it, each material's statements kept as text so that sweeps can edit them
// and parse again.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "scene/model.h"
#include "scene/mtl_data.h"

namespace illum {

struct MaterialLibrary {
  std::filesystem::path path;
  MtlLibrary library;                // texture paths resolved
  std::vector<std::string> blocks;   // per material: its statement lines, newmtl first
  std::vector<uint32_t> blockLines;  // per material: the file's line number of its newmtl
  LoadOptions options;               // search paths and read roots, for edited materials

  const MtlMaterial* find(const std::string& name) const;
  // "a, b, c" (or "none"), for a message about a name find() does not know.
  std::string names() const;
  // Material `material` with the statements of `block`, an edit of blocks[material] that keeps
  // the lines it does not change where they were (texture paths resolved as for the file).
  // Warnings name the file and the block's lines by their numbers in it.
  MtlMaterial parseEdited(size_t material, const std::string& block,
                          Diagnostics& diagnostics) const;
};

// Reads and parses `path` (throws LoadError when it cannot be read); warnings, with
// file:line, go to `diagnostics` (a syntax error is a warning: the statement is skipped).
MaterialLibrary loadMaterialLibrary(const std::filesystem::path& path, const LoadOptions& options,
                                    Diagnostics& diagnostics);

// The key values of a material for a label: "Kd 0.8 0.2 0.2  Ks 0.5  Ns 200 ...", at most
// `maxChars` characters.
std::string materialKeyValues(const MtlMaterial& material, size_t maxChars = 60);
// "illum 2" (or "illum - (PBR)" etc.) for a label.
std::string materialIllumLabel(const MtlMaterial& material);

}  // namespace illum
