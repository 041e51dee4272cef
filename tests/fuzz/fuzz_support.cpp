#include "fuzz_support.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <system_error>

namespace illum::fuzz {

namespace fs = std::filesystem;

namespace {

std::string safeName(std::string_view raw, size_t index) {
  std::string name;
  for (char c : raw) {
    if (name.size() >= 40) break;
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (ok && !(name.empty() && c == '.')) name.push_back(c);
  }
  return name.empty() ? "file" + std::to_string(index) : name;
}

}  // namespace

std::vector<InputFile> splitFiles(std::string_view data, std::string_view mainName) {
  std::vector<InputFile> files{{std::string(mainName), {}}};
  size_t start = 0, pos = 0;
  auto close = [&](size_t end) { files.back().text = data.substr(start, end - start); };
  while (pos < data.size()) {
    size_t eol = data.find('\n', pos);
    if (eol == std::string_view::npos) eol = data.size();
    std::string_view line = data.substr(pos, eol - pos);
    if (line.size() > 3 && line.substr(0, 3) == "@@ ") {
      close(pos);
      std::string name = safeName(line.substr(3), files.size());
      if (name == files.front().name) name = "file" + std::to_string(files.size());
      start = eol < data.size() ? eol + 1 : eol;
      bool replaced = false;
      for (size_t i = 1; i < files.size(); ++i) {
        if (files[i].name == name) {  // the later text wins; keep it last so close() fills it
          InputFile f = files[i];
          files.erase(files.begin() + ptrdiff_t(i));
          files.push_back(f);
          replaced = true;
          break;
        }
      }
      if (!replaced) files.push_back({name, {}});
    }
    pos = eol + 1;
  }
  close(data.size());
  return files;
}

PrivateFolder::PrivateFolder() {
  const char* tmp = std::getenv("TMPDIR");
  std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/illum-fuzz-XXXXXX";
  if (!::mkdtemp(pattern.data())) {
    std::perror("illum fuzz: mkdtemp");
    std::abort();
  }
  path_ = pattern;
}

PrivateFolder::~PrivateFolder() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

void PrivateFolder::clear() {
  std::error_code ec;
  for (fs::directory_iterator it(path_, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code ignored;
    fs::remove_all(it->path(), ignored);
  }
}

fs::path PrivateFolder::write(const std::vector<InputFile>& files) {
  clear();
  for (const InputFile& f : files) {
    std::ofstream out(path_ / f.name, std::ios::binary);
    out.write(f.text.data(), std::streamsize(f.text.size()));
  }
  return path_ / files.front().name;
}

PrivateFolder& privateFolder() {
  static PrivateFolder folder;
  return folder;
}

void propertyFailed(const char* what) {
  std::fprintf(stderr, "illum fuzz: property failed: %s\n", what);
  std::abort();
}

}  // namespace illum::fuzz
