// Shared by the fuzz targets (tests/fuzz/README.md) and the replay test that runs their
// regression inputs in the normal build (tests/unit/fuzz_replay).
//
// Multi-file inputs: a target that reads a folder (an OBJ with `call`ed files, a scene with its
// MTL and .rfl files) takes one byte string cut into files at lines of the form `@@ NAME`; the
// text before the first such line is the main file. Names are reduced to [A-Za-z0-9._-] (no
// leading dot, at most 40 characters), so every file lands in the target's private folder.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace illum::fuzz {

struct InputFile {
  std::string name;
  std::string_view text;
};

// Cuts `data` at `@@ NAME` lines; element 0 is `mainName` with the text before the first one.
// A name repeated later replaces the earlier file's text.
std::vector<InputFile> splitFiles(std::string_view data, std::string_view mainName);

// A folder of its own (mkdtemp under $TMPDIR) for the process's lifetime, emptied before each
// input and removed at exit.
class PrivateFolder {
 public:
  PrivateFolder();
  ~PrivateFolder();
  PrivateFolder(const PrivateFolder&) = delete;
  PrivateFolder& operator=(const PrivateFolder&) = delete;

  const std::filesystem::path& path() const { return path_; }
  void clear();
  // Writes every file; returns the path of files[0].
  std::filesystem::path write(const std::vector<InputFile>& files);

 private:
  std::filesystem::path path_;
};

PrivateFolder& privateFolder();

// The targets' entry points (one per file in tests/fuzz); each returns 0 as libFuzzer wants.
int fuzzObj(const uint8_t* data, size_t size);
int fuzzMtl(const uint8_t* data, size_t size);
int fuzzTextureOptions(const uint8_t* data, size_t size);
int fuzzRfl(const uint8_t* data, size_t size);
int fuzzSceneFile(const uint8_t* data, size_t size);
int fuzzSceneFolder(const uint8_t* data, size_t size);

// Stops the process the way a sanitizer finding does when a checked property fails, so the
// fuzzer keeps the input.
[[noreturn]] void propertyFailed(const char* what);

}  // namespace illum::fuzz

// One fuzz target per file: defines libFuzzer's entry point unless the replay test compiles
// all of them together (ILLUM_FUZZ_NO_MAIN).
#ifndef ILLUM_FUZZ_NO_MAIN
#define ILLUM_FUZZ_TARGET(fn)                                               \
  extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) { \
    return illum::fuzz::fn(data, size);                                     \
  }
#else
#define ILLUM_FUZZ_TARGET(fn)
#endif
