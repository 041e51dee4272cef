// The page illum lookdev --serve shows (issue #10): the image as it refines, swapped for the
// new one on every server-sent event, the pass, spp and timings, the material's statements,
// the error of a broken MTL and an exposure slider. Self-contained: no external URL.
#pragma once

#include <string>

namespace illum {

// The page with `stateJson` (the status the live mode serves at /state.json) filled in, its
// '<', '>', '&', U+2028 and U+2029 escaped: text from the files cannot end the script.
std::string lookdevPageHtml(const std::string& stateJson);

}  // namespace illum
