// Checkpoints: a film's exact sums and counts in a file beside the output (`OUT.exr.checkpoint`),
// so that an interrupted render resumes to the same bits as an uninterrupted one and sample
// ranges rendered apart merge exactly (issue #8). The file is a text header of `key=value`
// lines (the render's identity: version, scene hash, seed, settings, region, sample range),
// then the binary sums, then a hash of everything before it, so a truncated or damaged file is
// refused rather than read.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "film/film.h"

namespace illum {

using CheckpointFields = std::map<std::string, std::string>;

// The checkpoint path of an output: "<output>.checkpoint".
std::filesystem::path checkpointPath(const std::filesystem::path& output);

// Writes atomically. `fields` must not contain newlines. Returns "" or an error message.
std::string writeCheckpoint(const std::filesystem::path& path, const Film& film,
                            const CheckpointFields& fields);

// Reads a checkpoint written by writeCheckpoint. Returns "" or an error message.
std::string readCheckpoint(const std::filesystem::path& path, Film& film, CheckpointFields& fields);

}  // namespace illum
