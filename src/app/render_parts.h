// The parts of a render that `--crop`, `--tile` and `--samples` select, and the identity that
// decides whether a checkpoint may be resumed or parts merged (issue #8; README, Long renders).
#pragma once

#include <cstdint>
#include <string>

#include "app/scene_setup.h"
#include "film/checkpoint.h"
#include "integrators/renderer.h"

namespace illum {

// "--tile K/N": the image as a grid of `columns` x `rows` tiles, columns the largest divisor of
// N not above sqrt(N) (so 2 tiles are a top and a bottom half, 6 are 2 x 3), numbered from 0
// row by row from the top left; tile edges at floor(i * size / count). Returns "" or a message.
std::string tileRegion(const std::string& spec, int width, int height, PixelRegion& out);
// "--crop X0 Y0 X1 Y1": half-open, y from the top; must be non-empty and inside the image.
std::string cropRegion(const int (&bounds)[4], int width, int height, PixelRegion& out);
// "--samples A:B": sample indices A <= s < B, 0 <= A < B <= 2^24.
std::string sampleRange(const std::string& spec, uint32_t& begin, uint32_t& end);

// Hash of what the image depends on besides the render settings: the bytes of every file read
// (the OBJ and the files it calls, the MTL libraries, texture maps, spectral files and the
// environment map), the camera as rendered, the lookdev stage, lights and environment, the
// material policy. Call it once the scene is built (buildRender, or a lookdev stage).
std::string sceneHash(const PreparedScene& scene);

// The checkpoint fields that must match for a resume (all of them) or a merge (all but
// region and samples): version, scene hash, the camera as rendered, the lookdev stage ("off"
// without one), seed, resolution, depth, sampler, clamp, adaptive settings, channels and AOVs;
// then region ("x0 y0 x1 y1") and samples ("A B"). Settings read as the EXR metadata writes
// them ("off" for no clamp).
CheckpointFields renderIdentity(const PreparedScene& scene, const RenderSettings& settings);
// Keys that describe the part rather than the render: renderIdentity's region and samples,
// the state a checkpoint adds (complete, reached, sppRequested), and the EXR metadata it keeps
// for merge (kMetaPrefix: paths as given, which may differ between parts of one render).
inline constexpr const char* kMetaPrefix = "meta:";
inline bool isPartKey(const std::string& key) {
  return key == "region" || key == "samples" || key == "complete" || key == "reached" ||
         key == "sppRequested" || key.rfind(kMetaPrefix, 0) == 0;
}

// The EXR metadata keys that describe the render as a whole rather than this part or run
// (software, illum/version, seed, scene hash, policy, settings, AOVs and id tables, colour
// config, environment, ...): a checkpoint keeps them as kMetaPrefix + key, so that merge
// writes them from the checkpoints alone.
bool isRenderMetadata(const std::string& key);

// OpenEXR's capDate ("YYYY:MM:DD HH:MM:SS"), now, in UTC: as render and merge write it.
std::string capDateNow();

// "" when `stored` (a checkpoint's fields) may be continued by a render of `wanted`; else why
// not, naming the first field that differs: "its seed is 5, <whose> is 0" (whose: "this
// render's" for a resume, "the first part's" for a merge). noiseThreshold is compared before
// adaptiveMinSpp.
std::string identityMismatch(const CheckpointFields& stored, const CheckpointFields& wanted,
                             bool includeParts, const std::string& whose = "this render's");

}  // namespace illum
