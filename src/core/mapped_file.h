// A whole file's contents, read-only, for the text readers (OBJ, MTL, OBJ `call`): a private
// file mapping where the file can be mapped, else a copy read into memory. The mapping is
// released with the object.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace illum {

// Why `path` is not a regular file one can read, "" when it is: "no such file", "a directory",
// "not a regular file" (a FIFO, a device), or the system's reason ("Too many levels of symbolic
// links", "Permission denied").
std::string notReadableFileWhy(const std::filesystem::path& path);

class MappedFile {
 public:
  enum class Status {
    Ok,
    CannotOpen,  // open() failed (no such file, permission, ...)
    Directory,   // the path names a directory
    NotRegular,  // a FIFO, device, socket, ...: reading it could block or never end
    ReadFailed,  // opened, but the contents could not be read
  };

  MappedFile() = default;
  ~MappedFile();
  MappedFile(MappedFile&& other) noexcept;
  MappedFile& operator=(MappedFile&& other) noexcept;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  // Opens and maps (or reads) a regular file; anything else is refused without reading it (the
  // open does not wait for a FIFO's writer). On failure the object stays empty.
  Status open(const std::filesystem::path& path);

  std::string_view text() const { return mapped_ ? std::string_view(map_, size_) : copy_; }
  // True when text() is the file's own pages (a private read-only mapping): pages already read
  // may be dropped from the process and read back from the file if touched again.
  bool isMapping() const { return mapped_; }

  // For a reader that walks a mapping's text front to back without keeping it resident: maps
  // [from, to) in at once (one system call instead of a page fault per few pages; only a hint,
  // where MADV_POPULATE_READ is unknown the pages fault in as read) ...
  static void mapIn(const char* from, const char* to);
  // ... and drops the whole pages of [from, to) from the process again: they are the file's own
  // pages of a private read-only mapping, so the kernel reads them back from the page cache if
  // anything touches them again. Returns where it stopped (pass it as the next `from`).
  static const char* drop(const char* from, const char* to);

 private:
  void release();
  const char* map_ = nullptr;
  size_t size_ = 0;
  bool mapped_ = false;
  std::string copy_;  // the contents when the file could not be mapped
};

}  // namespace illum
