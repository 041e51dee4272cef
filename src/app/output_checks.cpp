#include "app/output_checks.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>

#include "app/cli.h"
#include "scene/scene_description.h"

namespace illum {

OutputPlan planOutputs(const std::string& outputOpt, const std::string& previewOpt, bool noPreview,
                       const SceneDescription& d) {
  OutputPlan plan;
  plan.output = !outputOpt.empty() ? std::filesystem::path(outputOpt)
                : !d.output.file.empty()
                    ? d.output.file
                    : std::filesystem::path(d.objPath.stem().string() + ".exr");
  plan.outputFrom = !outputOpt.empty() ? "-o" : !d.output.file.empty() ? "output.file" : "default";
  plan.preview = !previewOpt.empty() ? std::filesystem::path(previewOpt) : d.output.preview;
  plan.previewFrom = !previewOpt.empty() ? "--preview" : "output.preview";
  if (previewOpt.empty() && !outputOpt.empty() && !d.output.preview.empty())
    plan.preview = std::filesystem::path(outputOpt).replace_extension(d.output.preview.extension());
  plan.exrOutput = lowerExtension(plan.output) == ".exr";
  plan.displayOutput = isDisplayImagePath(plan.output);
  if (plan.displayOutput && previewOpt.empty()) plan.preview.clear();
  if (noPreview) plan.preview.clear();
  return plan;
}

namespace fs = std::filesystem;

std::string outputNotWritable(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return "cannot write " + path.string() + ": it is a directory";
  // The writer creates missing directories: probe the nearest one that exists.
  fs::path dir = fs::absolute(path, ec).parent_path();
  while (!dir.empty() && !fs::exists(dir, ec) && dir != dir.parent_path()) dir = dir.parent_path();
  if (!fs::is_directory(dir, ec))
    return "cannot write " + path.string() + ": " + dir.string() + " is not a directory";
  const fs::path probe = dir / (".illum-write-test-" + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0)
    return "cannot write " + path.string() + ": " + std::strerror(errno) + " (in " + dir.string() +
           ")";
  ::close(fd);
  ::unlink(probe.c_str());
  return "";
}

// What makes two paths one file: device and inode where the file exists (so ./a.exr, a.exr, a
// symlink to it and a hard link agree), else the absolute path with symlinks resolved as far
// as it exists. The rest is normalised as text, as the writer will create it: out/new/../a.exr
// is out/a.exr once out/new exists.
std::string fileIdentity(const fs::path& path) {
  std::error_code ec;
  fs::path resolved = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) resolved = fs::absolute(path, ec);
  resolved = resolved.lexically_normal();
  struct stat st;
  if (::stat(resolved.c_str(), &st) == 0) return fmt::format("inode {}:{}", st.st_dev, st.st_ino);
  return "path " + resolved.string();
}

bool samePath(const fs::path& a, const fs::path& b) { return fileIdentity(a) == fileIdentity(b); }

std::string lowerExtension(const fs::path& path) {
  std::string name = path.filename().string();
  const size_t dot = name.rfind('.');
  std::string extension = dot == std::string::npos ? std::string() : name.substr(dot);
  for (char& c : extension) c = char(std::tolower((unsigned char)c));
  return extension;
}

bool isDisplayImagePath(const fs::path& path) {
  const std::string e = lowerExtension(path);
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".tif" || e == ".tiff";
}

std::string previewFormatProblem(const fs::path& preview, std::string_view from) {
  if (preview.empty() || isDisplayImagePath(preview)) return "";
  return fmt::format(
      "{} {}: a preview is a display-referred .png, .jpg or .tif (through the OCIO view); the "
      "scene-linear image is the EXR",
      from, preview.string());
}

std::string outputsConflict(const fs::path& output, const fs::path& preview,
                            std::string_view outputFrom, std::string_view previewFrom) {
  if (preview.empty() || !samePath(output, preview)) return "";
  return fmt::format(
      "{} {} is the same file as {} {}: the preview would replace the render; choose another "
      "name",
      previewFrom, preview.string(), outputFrom, output.string());
}

std::string outputOverInput(const std::vector<std::pair<std::string, fs::path>>& outputs,
                            const std::vector<NamedInput>& inputs) {
  for (const auto& [flag, output] : outputs) {
    if (output.empty()) continue;
    for (const NamedInput& input : inputs)
      if (!input.path.empty() && samePath(output, input.path))
        return fmt::format("{} {} is {}, which it would replace; choose another name", flag,
                           output.string(), input.what);
  }
  return "";
}

OutputProblem checkOutputs(const OutputPlan& plan, const SceneDescription& d, bool allowOutside) {
  const fs::path &output = plan.output, &preview = plan.preview;
  // Outputs a scene file names stay inside its folder or the current directory (SECURITY); -o
  // and --preview (and a preview moved next to -o) are the user's own word.
  if (!allowOutside && !d.sceneFile.empty()) {
    const fs::path sceneDir = d.sceneFile.parent_path();
    const bool previewFromScene = plan.previewFrom == "output.preview" && plan.outputFrom != "-o";
    for (const std::string& problem :
         {plan.outputFrom == "output.file" ? sceneOutputOutside(output, sceneDir, "file")
                                           : std::string(),
          previewFromScene ? sceneOutputOutside(preview, sceneDir, "preview") : std::string()})
      if (!problem.empty()) return {kExitWrite, problem};
  }
  for (const std::string& problem :
       {outputsConflict(output, preview, plan.outputFrom, plan.previewFrom),
        outputNotWritable(output), preview.empty() ? std::string() : outputNotWritable(preview)})
    if (!problem.empty()) return {kExitWrite, problem};
  if (std::string problem = previewFormatProblem(preview, plan.previewFrom); !problem.empty())
    return {kExitUsage, problem};
  if (!plan.exrOutput && !plan.displayOutput)
    return {kExitUsage,
            fmt::format("cannot write '{}': {} takes .exr (scene-linear float) or .png, .jpg, "
                        ".tif (display-referred, through the OCIO view); for Radiance .hdr or "
                        "float TIFF, convert the EXR (e.g. oiiotool out.exr -o out.hdr)",
                        output.string(), plan.outputFrom == "default" ? "-o" : plan.outputFrom)};
  return {};
}

bool pathInside(const fs::path& path, const fs::path& dir) {
  std::error_code ec1, ec2;
  const fs::path p = fs::weakly_canonical(fs::absolute(path), ec1);
  const fs::path d = fs::weakly_canonical(fs::absolute(dir), ec2);
  if (ec1 || ec2) return false;
  auto pi = p.begin();
  for (auto di = d.begin(); di != d.end(); ++di, ++pi) {
    if (di->empty()) continue;  // a trailing separator
    if (pi == p.end() || *pi != *di) return false;
  }
  return true;
}

std::string sceneOutputOutside(const fs::path& output, const fs::path& sceneDir, const char* key) {
  if (output.empty()) return "";
  if (pathInside(output, sceneDir.empty() ? fs::path(".") : sceneDir) ||
      pathInside(output, fs::current_path()))
    return "";
  return fmt::format(
      "the scene file's [output] {} is {}, outside the scene's folder and the current "
      "directory: refused (name the file with -o/--preview, or pass --allow-outside)",
      key, output.string());
}

OutputLock::OutputLock(const fs::path& output) {
  std::error_code ec;
  fs::path dir = fs::absolute(output, ec).parent_path();
  fs::create_directories(dir, ec);
  fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd_ >= 0) ::flock(fd_, LOCK_EX);  // waits for another render's write phase
}

OutputLock::~OutputLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock
}

}  // namespace illum
