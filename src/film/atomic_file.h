// Atomic file replacement shared by the EXR and preview writers (DESIGN.md §8): the image is
// written to a hidden temporary file in the target's directory (same filesystem, so rename() is
// atomic) and renamed over the target only once it is complete.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace illum::detail {

// "<dir>/.<name>.tmp-<pid>-<n><ext>": hidden, unique per process and call, and it keeps the
// target's extension because OIIO picks the format from it.
std::filesystem::path temporarySibling(const std::filesystem::path& target);

// Creates the parent directories if needed, calls `write(tmp)` (returns "" or an error message;
// exceptions are caught), flushes the file to disk and renames it over `target`. On any failure
// the temporary file is removed and a message naming `target` is returned; `what` names the kind
// of file for the message ("EXR", "preview").
std::string writeAtomically(const std::filesystem::path& target, const char* what,
                            const std::function<std::string(const std::filesystem::path&)>& write);

}  // namespace illum::detail
