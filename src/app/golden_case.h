// The cases of a golden-image suite (`illum test`, README "Using illum in your CI") and their
// NAME.json notes: where the scene, the reference and the note are, how the test is rendered and
// compared, and what the reference's making recorded.
//
// Layouts:
// - one folder per case, DIR/NAME/ holding NAME.toml (and what it reads), the reference NAME.exr
//   and the note NAME.json; "scene" in the note is relative to DIR/NAME (default NAME.toml);
// - split (ours: `illum test scenes --references reference_images`): REFS/NAME/ holds NAME.exr
//   and NAME.json, and "scene" is relative to the scenes folder (default NAME/NAME.toml).
#pragma once

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/json.h"
#include "film/image_comparison.h"

namespace illum {

enum class GoldenMode {
  Threshold,    // seed and spp pinned: the render is compared tightly, pixel by pixel and by
                // material region
  Statistical,  // the reference was rendered at other settings: Welch's test against its
                // variance layer
  Flip,         // ꟻLIP mean against compare.flip_fail (plus the thresholds)
};
const char* goldenModeName(GoldenMode mode);

struct GoldenLayout {
  std::filesystem::path scenes;      // DIR
  std::filesystem::path references;  // --references (empty: the cases' own folders)
  bool split() const { return !references.empty(); }
};

struct GoldenCase {
  std::string name;
  std::filesystem::path folder;     // holds the reference and the note
  std::filesystem::path sceneRoot;  // what the note's "scene" is relative to
  std::filesystem::path scene, reference, note;
  Json json;  // the note as read (an empty object when it does not exist yet)
  GoldenMode mode = GoldenMode::Threshold;
  std::vector<std::string> overrides;           // --set for the test render (and the reference)
  std::vector<std::string> referenceOverrides;  // appended for the reference render
  ComparisonOptions compare;
  // Per material region (the test's materialid AOV): the largest allowed relative change of a
  // region's mean in any of R, G, B. NaN: not checked.
  double regionTolerance = NAN;
  std::vector<std::string> knownWarnings;  // warnings the reference render gave too
  // The seed and spp the reference was rendered with (the note's "generated", which --update
  // writes): threshold mode renders the test with them. Unset for a hand-made note.
  std::optional<uint32_t> referenceSeed;
  std::optional<int> referenceSpp;
  std::string error;  // why the case cannot run
};

// Tolerances written into a new note (and used for keys a note leaves out): since the test
// renders with the reference's own seed and spp, its pixels should be the same bits.
//   fail 1e-4 with failrelative 0.01 (a pixel fails when it changes by more than 1%),
//   failpercent 0.02, hardfail 0.5, warn 0 (any change at all warns), regions 0.005.
Json defaultCompareJson(GoldenMode mode);

// The cases of a suite, sorted by name. Problems (a reference folder without its note, a note
// that does not parse, a scene or reference that is missing) are reported in GoldenCase::error;
// with `update` a missing note or reference is not a problem, and scenes without a case become
// new cases. A layout folder that does not exist gives one case with the error.
std::vector<GoldenCase> discoverGoldenCases(const GoldenLayout& layout, bool update);

// Reads the note's mode, overrides, compare and warnings keys into `c` ("" or the problem).
std::string readGoldenNote(GoldenCase& c);

}  // namespace illum
