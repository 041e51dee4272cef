// Texture statement arguments (`map_Kd -s 2 2 -o 0.5 file.png`, obj-mtl-spec.md §2.7): the
// input is the text after the keyword, split at blanks as the MTL lexer splits it.
#include "fuzz_support.h"
#include "scene/mtl_parser.h"

namespace illum::fuzz {

int fuzzTextureOptions(const uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> args;
  size_t i = 0;
  while (i < input.size()) {
    while (i < input.size() &&
           (input[i] == ' ' || input[i] == '\t' || input[i] == '\n' || input[i] == '\r'))
      ++i;
    size_t j = i;
    while (j < input.size() && input[j] != ' ' && input[j] != '\t' && input[j] != '\n' &&
           input[j] != '\r')
      ++j;
    if (j > i) args.push_back(input.substr(i, j - i));
    i = j;
  }
  TextureMap map;
  size_t warnings = 0;
  (void)parseTextureArgs(args, map, [&](std::string_view at, std::string msg) {
    // `at` must point into one of the arguments: the MTL parser turns it into a column.
    bool inside = false;
    for (std::string_view a : args)
      inside |= at.data() >= a.data() && at.data() + at.size() <= a.data() + a.size();
    if (!at.empty() && !inside) propertyFailed("a texture option warning points outside its line");
    ++warnings;
  });
  return 0;
}

}  // namespace illum::fuzz

ILLUM_FUZZ_TARGET(fuzzTextureOptions)
