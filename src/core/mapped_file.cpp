#include "core/mapped_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <utility>

#include "core/page_release.h"

namespace illum {

std::string notReadableFileWhy(const std::filesystem::path& path) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (std::filesystem::is_regular_file(st)) return {};
  if (std::filesystem::is_directory(st)) return "a directory, not a file";
  if (ec && ec != std::errc::no_such_file_or_directory) return ec.message();
  if (!std::filesystem::exists(st)) return "no such file";
  return "not a regular file";
}

MappedFile::~MappedFile() { release(); }

MappedFile::MappedFile(MappedFile&& other) noexcept { *this = std::move(other); }

MappedFile& MappedFile::operator=(MappedFile&& other) noexcept {
  if (this != &other) {
    release();
    map_ = std::exchange(other.map_, nullptr);
    size_ = std::exchange(other.size_, 0);
    mapped_ = std::exchange(other.mapped_, false);
    copy_ = std::move(other.copy_);
    other.copy_.clear();
  }
  return *this;
}

void MappedFile::release() {
  if (mapped_) ::munmap(const_cast<char*>(map_), size_);
  map_ = nullptr;
  size_ = 0;
  mapped_ = false;
  copy_.clear();
}

MappedFile::Status MappedFile::open(const std::filesystem::path& path) {
  release();
  // O_NONBLOCK: opening a FIFO must not wait for a writer; anything but a regular file is
  // refused (a FIFO or device would block or never end).
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return Status::CannotOpen;
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    const bool directory = S_ISDIR(st.st_mode);
    ::close(fd);
    return directory ? Status::Directory : Status::NotRegular;
  }
  const size_t size = size_t(st.st_size);
  if (size == 0) {
    ::close(fd);
    return Status::Ok;
  }
  // Not MAP_POPULATE: a reader may map the text in stretch by stretch and drop what it has read
  // (the OBJ parser does), so that the whole file is never resident at once.
  void* map = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  if (map == MAP_FAILED) {
    // not mappable (a special file system): read it
    char buffer[1 << 16];
    ssize_t n;
    while ((n = ::read(fd, buffer, sizeof buffer)) > 0) copy_.append(buffer, size_t(n));
    ::close(fd);
    if (n < 0) {
      copy_.clear();
      return Status::ReadFailed;
    }
    return Status::Ok;
  }
  ::close(fd);
  ::madvise(map, size, MADV_SEQUENTIAL);
  map_ = static_cast<const char*>(map);
  size_ = size;
  mapped_ = true;
  return Status::Ok;
}

void MappedFile::mapIn(const char* from, const char* to) {
  const uintptr_t page = uintptr_t(::sysconf(_SC_PAGESIZE));
  const uintptr_t b = uintptr_t(from) & ~(page - 1);
  ::madvise(reinterpret_cast<void*>(b), uintptr_t(to) - b, MADV_POPULATE_READ);
}

const char* MappedFile::drop(const char* from, const char* to) {
  return static_cast<const char*>(releaseConsumedPages(from, to));
}

}  // namespace illum
