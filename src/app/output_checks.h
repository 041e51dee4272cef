// Checks on the output paths made before any work is done, so that a render is never wasted on
// a file it cannot write (reliability issue, defect 8).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace illum {

struct SceneDescription;

// The files a render writes, from -o, --preview, --no-preview and the scene's [output].
struct OutputPlan {
  std::filesystem::path output;   // -o, else output.file, else "<obj stem>.exr"
  std::filesystem::path preview;  // "" = none
  bool displayOutput = false;     // -o is a PNG, JPEG or TIFF (display-referred, OCIO view)
  bool exrOutput = true;          // -o is an EXR
  std::string outputFrom;         // "-o", "output.file", "default"
  std::string previewFrom;        // "--preview", "output.preview"
};
// -o names the format; --preview wins over output.preview, which moves next to -o's file (same
// name as the EXR, the preview's extension) when -o redirects the output; a display-referred
// -o is the preview already; --no-preview drops any.
OutputPlan planOutputs(const std::string& output, const std::string& preview, bool noPreview,
                       const SceneDescription& scene);

// Why `path` cannot be written by the atomic writer (a temporary file in its directory, then a
// rename, missing directories created), or "" when it can. Probes by creating and removing a
// temporary file in the nearest existing directory.
std::string outputNotWritable(const std::filesystem::path& path);

// Why the output and the preview cannot be these two paths ("" when they can): a preview
// written over the EXR would silently replace the render with a display image. The message
// names them as `outputFrom` ("-o", "output.file") and `previewFrom`.
std::string outputsConflict(const std::filesystem::path& output,
                            const std::filesystem::path& preview,
                            std::string_view outputFrom = "-o",
                            std::string_view previewFrom = "--preview");

// What makes two paths one file: device and inode where it exists (./a.exr, a.exr, a symlink
// and a hard link agree), else the absolute path, symlinks resolved as far as it exists.
std::string fileIdentity(const std::filesystem::path& path);
// Whether two paths name one file (their fileIdentity).
bool samePath(const std::filesystem::path& a, const std::filesystem::path& b);

// The extension in lower case; a file named ".exr" has the extension ".exr".
std::string lowerExtension(const std::filesystem::path& path);

// Whether `path` names a display-referred image illum writes: .png, .jpg/.jpeg, .tif/.tiff.
bool isDisplayImagePath(const std::filesystem::path& path);

// Why `preview` (named by `from`, "--preview" or "output.preview") is not a file name a preview
// can be written to, or "". Checked before any work is done.
std::string previewFormatProblem(const std::filesystem::path& preview, std::string_view from);

// Whether `path` (symlinks resolved, as far as it exists) lies inside `dir`.
bool pathInside(const std::filesystem::path& path, const std::filesystem::path& dir);

// Why an output path named by a scene file may not be written ("" when it may): it must
// resolve inside the scene file's folder or the current directory, so that a scene from an
// untrusted asset pack cannot overwrite ~/.bashrc. `-o`, `--preview` and `--allow-outside`
// are the user's own word and are not checked.
std::string sceneOutputOutside(const std::filesystem::path& output,
                               const std::filesystem::path& sceneDir, const char* key);

// A file a command reads, and what it is to the command ("the OBJ", "a texture of material 'a'").
struct NamedInput {
  std::filesystem::path path;
  std::string what;
};

// Why one of `outputs` (the flag or key that named it, the path) would replace one of the
// command's `inputs` (a preview written over a texture, an EXR over the environment map), or
// "" when none would.
std::string outputOverInput(
    const std::vector<std::pair<std::string, std::filesystem::path>>& outputs,
    const std::vector<NamedInput>& inputs);

// What checkOutputs() found: the exit code a render gives for it (kExitOk: nothing) and why.
struct OutputProblem {
  int exitCode = 0;
  std::string message;
};

// The checks a render makes of its outputs before any work is done, in order, and illum info
// reports the same (it tells what that render will do): outputs a scene file names must stay
// in its folder or the current directory unless `allowOutside` (exit 4); the preview must not
// be the output, and both must be writable (exit 4); the preview must be a display image and -o
// an EXR or one (exit 1).
OutputProblem checkOutputs(const OutputPlan& plan, const SceneDescription& scene,
                           bool allowOutside);

// An advisory lock (flock) on the output's directory, held while the EXR and its preview are
// written, so that concurrent renders to one path leave a pair from the same run (reliability
// issue, defect 8). Renders to other directories never wait for each other.
class OutputLock {
 public:
  explicit OutputLock(const std::filesystem::path& output);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace illum
