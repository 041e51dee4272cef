// MappedFile (core/mapped_file.h): a regular file's text, mapped or read; everything else is
// refused without reading it.
#include "core/mapped_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>

#include "temp_dir.h"

namespace illum {
namespace {

using testing::TempDir;

TEST(MappedFile, MapsARegularFileAndUnmapsOnMove) {
  TempDir dir("mapped");
  const auto path = dir.write("a.obj", "v 1 2 3\n");
  MappedFile file;
  ASSERT_EQ(file.open(path), MappedFile::Status::Ok);
  EXPECT_EQ(file.text(), "v 1 2 3\n");
  EXPECT_TRUE(file.isMapping());
  MappedFile moved = std::move(file);
  EXPECT_EQ(moved.text(), "v 1 2 3\n");
  EXPECT_TRUE(file.text().empty());
  EXPECT_FALSE(file.isMapping());
}

TEST(MappedFile, EmptyFileIsEmptyText) {
  TempDir dir("mapped-empty");
  MappedFile file;
  ASSERT_EQ(file.open(dir.write("empty.mtl", "")), MappedFile::Status::Ok);
  EXPECT_TRUE(file.text().empty());
}

TEST(MappedFile, RefusesWhatIsNotARegularFile) {
  TempDir dir("mapped-refuse");
  MappedFile file;
  EXPECT_EQ(file.open(dir.path() / "missing.obj"), MappedFile::Status::CannotOpen);
  EXPECT_EQ(file.open(dir.path()), MappedFile::Status::Directory);
  const auto fifo = dir.path() / "fifo.obj";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(file.open(fifo), MappedFile::Status::NotRegular);  // returns at once, no writer
  EXPECT_TRUE(file.text().empty());
}

// Why a path is no file to read: each case its own words, a file none.
TEST(MappedFile, NotReadableFileWhySaysWhy) {
  TempDir dir("mapped-why");
  const auto file = dir.write("f.txt", "x");
  std::filesystem::create_directories(dir.path() / "d");
  std::filesystem::create_symlink(dir.path() / "l2", dir.path() / "l1");
  std::filesystem::create_symlink(dir.path() / "l1", dir.path() / "l2");
  ASSERT_EQ(::mkfifo((dir.path() / "fifo").c_str(), 0600), 0);
  EXPECT_EQ(notReadableFileWhy(file), "");
  EXPECT_EQ(notReadableFileWhy(dir.path() / "d"), "a directory, not a file");
  EXPECT_EQ(notReadableFileWhy(dir.path() / "none"), "no such file");
  EXPECT_EQ(notReadableFileWhy(dir.path() / "fifo"), "not a regular file");
  EXPECT_NE(notReadableFileWhy(dir.path() / "l1").find("symbolic links"), std::string::npos);
}

}  // namespace
}  // namespace illum
