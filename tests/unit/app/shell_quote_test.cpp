// The command lines illum prints to be run again ("continue with:", illum/commandLine) are read
// back by a real shell as the same words.
#include "app/shell_quote.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

namespace illum {
namespace {

// The words /bin/sh makes of `line`, one per line of printf's output.
std::vector<std::string> wordsOf(const std::string& line) {
  const std::string cmd = "printf '%s\\n' " + line;
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[256];
  for (size_t n; p && (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  if (p) pclose(p);
  std::vector<std::string> words;
  for (size_t b = 0, e; (e = out.find('\n', b)) != std::string::npos; b = e + 1)
    words.push_back(out.substr(b, e - b));
  return words;
}

// "o u't.exr" was printed as 'o u't.exr' (an unterminated quote) and 'a$HOME;b.exr' unquoted
// (the shell expanded $HOME and split the command at ';').
TEST(ShellQuote, CommandLinesReadBackAsTheSameWords) {
  const std::vector<std::string> words = {
      "illum",  "render",       "scene.toml",    "-o",    "o u't.exr", "--preview", "a$HOME;b.exr",
      "--set",  "render.spp=4", "x--resume.exr", "*.exr", "~/x",       "tab\there", "back\\slash",
      "\"dq\"", "#hash",        "semi;colon",    "a|b",   "(p)",       "!bang"};
  std::vector<const char*> argv;
  for (const std::string& w : words) argv.push_back(w.c_str());
  const std::string line = shellCommandLine(int(argv.size()), argv.data());
  EXPECT_EQ(wordsOf(line), words) << line;
  // Plain words stay as they are, so the line reads as typed.
  EXPECT_EQ(line.substr(0, 36), "illum render scene.toml -o 'o u'\\''t") << line;
  EXPECT_NE(line.find(" --set render.spp=4 "), std::string::npos) << line;
  EXPECT_EQ(shellWord(""), "''");
}

}  // namespace
}  // namespace illum
