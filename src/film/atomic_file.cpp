#include "film/atomic_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <exception>
#include <system_error>

#include "core/temp_files.h"

namespace fs = std::filesystem;

namespace illum::detail {
namespace {

// fsync so that a crash or power loss after the rename cannot expose an empty file.
bool syncFile(const fs::path& p) {
  int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

}  // namespace

fs::path temporarySibling(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  fs::path dir = target.parent_path();
  std::string name = fmt::format(".{}.tmp-{}-{}{}", target.filename().string(), ::getpid(),
                                 counter.fetch_add(1), target.extension().string());
  return dir.empty() ? fs::path(name) : dir / name;
}

std::string writeAtomically(const fs::path& target, const char* what,
                            const std::function<std::string(const fs::path&)>& write) {
  if (target.empty() || target.filename().empty())
    return fmt::format("cannot write {} \"{}\": not a file path", what, target.string());
  std::error_code ec;
  fs::path dir = target.parent_path();
  if (!dir.empty() && !fs::is_directory(dir, ec)) {
    fs::create_directories(dir, ec);
    if (ec)
      return fmt::format("cannot write {} {}: cannot create directory {}: {}", what,
                         target.string(), dir.string(), ec.message());
  }

  const fs::path tmp = temporarySibling(target);
  const TemporaryFileGuard guard(tmp);  // a termination signal removes it too
  std::string error;
  try {
    error = write(tmp);
  } catch (const std::exception& e) {
    error = e.what();
  } catch (...) {
    error = "unknown error";
  }
  if (error.empty() && !syncFile(tmp))
    error = fmt::format("cannot flush temporary file {}", tmp.string());
  if (error.empty()) {
    fs::rename(tmp, target, ec);
    if (ec)
      error = fmt::format("cannot rename {} to it: {}", tmp.filename().string(), ec.message());
  }
  if (!error.empty()) {
    fs::remove(tmp, ec);  // never leave a partial file behind
    return fmt::format("cannot write {} {}: {}", what, target.string(), error);
  }
  return {};
}

}  // namespace illum::detail
