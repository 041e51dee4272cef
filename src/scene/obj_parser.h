// OBJ reader (obj-mtl-spec.md §1.1-1.5, §1.9-1.10, §4, §5): one pass over the text, split
// across threads at statement boundaries; the result never depends on the thread count.
#pragma once

#include <filesystem>
#include <string_view>
#include <vector>

#include "core/diagnostics.h"
#include "scene/obj_data.h"

namespace illum {

struct ObjParseOptions {
  int threads = 0;  // 0 = all cores, 1 = single-threaded
  // false: plain faces (the fast path's `f` lines) are counted in ObjData::counted instead of
  // being stored in ObjData::faces/corners, which then hold only the other faces. For callers
  // that need counts and bounds but no mesh (illum info); the memory is most of the parse's.
  bool storeFaces = true;
  // With storeFaces false: also keep the three position indices of each counted triangle
  // (ObjData::CountedFaces::triangleCornerParts), while every counted face is a triangle without
  // vn, so that the auto view can weigh the faces' directions without a mesh (illum info).
  bool recordCountedTriangles = false;
  // The text is a private read-only file mapping: pages already parsed may be dropped from the
  // process (MADV_DONTNEED; they read back from the file if touched again). Internal to
  // parseObjFile; never set it for text in ordinary memory.
  bool textIsFileMapping = false;
  // `call`ed files are read only inside these folder trees, symlinks resolved (empty: anywhere;
  // LoadOptions::allowedRoots, README's Security).
  std::vector<std::filesystem::path> allowedRoots;
};

// Parses OBJ text. `fileName` is used in messages and stored as ObjData::files[0].
// threads: 0 = all cores, 1 = single-threaded. Small inputs are always parsed on one thread.
// `call file.obj [args]` (§1.3) reads the file relative to fileName's directory as textual
// inclusion (numbering and state continue; `$n` = n-th argument); each called file is appended
// once to ObjData::files and its elements' SourceLoc::file and diagnostics name it. The call
// statement itself stays in unrenderedStatements (keyword "call", no warning). `csh` never runs.
ObjData parseObjText(std::string_view text, std::string_view fileName, Diagnostics& diagnostics,
                     int threads = 0);
ObjData parseObjText(std::string_view text, std::string_view fileName, Diagnostics& diagnostics,
                     const ObjParseOptions& options);

// Reads (memory-maps) and parses a file. Throws LoadError (scene/model.h) only when the file
// cannot be opened or read.
ObjData parseObjFile(const std::filesystem::path& path, Diagnostics& diagnostics, int threads = 0);
ObjData parseObjFile(const std::filesystem::path& path, Diagnostics& diagnostics,
                     ObjParseOptions options);

// Tuning knob for tests: inputs smaller than this many bytes are parsed as one chunk, and no
// chunk is smaller than it (default 1 MiB). Setting it small forces many chunks.
void setObjChunkSizeForTesting(size_t bytes);

// `call` bombs: files called again after their first inclusion may add up to this many bytes
// of text (default 256 MiB; 0 restores it); past it, repeated calls are skipped with a warning.
void setObjRepeatedCallLimitForTesting(size_t bytes);

}  // namespace illum
