#include "app/output_checks.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>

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
  if (previewOpt.empty() && !outputOpt.empty() && !d.output.preview.empty())
    plan.preview = std::filesystem::path(outputOpt).replace_extension(d.output.preview.extension());
  std::string extension = plan.output.extension().string();
  for (char& c : extension) c = char(std::tolower((unsigned char)c));
  plan.exrOutput = extension == ".exr";
  plan.displayOutput = extension == ".png" || extension == ".jpg" || extension == ".jpeg" ||
                       extension == ".tif" || extension == ".tiff";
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

std::string outputsConflict(const fs::path& exr, const fs::path& preview) {
  if (preview.empty()) return "";
  std::error_code ec1, ec2;
  const fs::path a = fs::weakly_canonical(fs::absolute(exr), ec1);
  const fs::path b = fs::weakly_canonical(fs::absolute(preview), ec2);
  if (!ec1 && !ec2 && a == b)
    return "--preview " + preview.string() +
           " is the EXR output itself: the display image would replace the render; choose "
           "another name";
  return "";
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
