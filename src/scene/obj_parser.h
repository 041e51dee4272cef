// OBJ reader (obj-mtl-spec.md §1.1-1.5, §1.9-1.10, §4, §5): one pass over the text, split
// across threads at statement boundaries; the result never depends on the thread count.
#pragma once

#include <filesystem>
#include <string_view>

#include "core/diagnostics.h"
#include "scene/obj_data.h"

namespace illum {

// Parses OBJ text. `fileName` is used in messages and stored as ObjData::files[0].
// threads: 0 = all cores, 1 = single-threaded. Small inputs are always parsed on one thread.
// `call file.obj [args]` (§1.3) reads the file relative to fileName's directory as textual
// inclusion (numbering and state continue; `$n` = n-th argument); each called file is appended
// once to ObjData::files and its elements' SourceLoc::file and diagnostics name it. The call
// statement itself stays in unrenderedStatements (keyword "call", no warning). `csh` never runs.
ObjData parseObjText(std::string_view text, std::string_view fileName, Diagnostics& diagnostics,
                     int threads = 0);

// Reads (memory-maps) and parses a file. Throws LoadError (scene/model.h) only when the file
// cannot be opened or read.
ObjData parseObjFile(const std::filesystem::path& path, Diagnostics& diagnostics, int threads = 0);

// Tuning knob for tests: inputs smaller than this many bytes are parsed as one chunk, and no
// chunk is smaller than it (default 1 MiB). Setting it small forces many chunks.
void setObjChunkSizeForTesting(size_t bytes);

}  // namespace illum
