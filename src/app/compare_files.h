// `illum compare` on files and folders: loads the images (EXR through OpenEXR with every channel,
// other formats through the imaging module), pairs the files of two folders by relative name,
// runs film/image_comparison.h on each pair and writes the requested images (difference, ꟻLIP
// map, statistical failure map). The golden tests and `illum test` call this too.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "film/image_comparison.h"

namespace illum {

struct CompareFilesRequest {
  std::string reference, test;  // files, or two folders, or a file and a folder
  std::string secondReference;  // statistical mode: a second render of the reference
  ComparisonOptions options;
  // Outputs; in folder mode each names a folder that gets one file per case (the case's
  // relative name with .exr for the difference, .png for the maps).
  std::string diff, flipMap, statisticalMap;
  bool diffAbsolute = false;
  double diffScale = 1.0;
};

// An output the caller writes itself (--json, --junit): its flag and path ("-" is stdout).
struct OutputFlag {
  std::string flag, path;
};

// Why an output would replace an input image or another output ("" when none would), found
// before anything is read: "--diff a.exr is the reference image itself", "--diff ref would
// write ref/a.exr, which is an image of the reference folder", "--json x and --diff x name the
// same file". Paths are compared as files (./a.exr is a.exr, symlinks and hard links too).
std::string outputOverwrites(const CompareFilesRequest& request,
                             const std::vector<OutputFlag>& reports);

// A writer's error as the user named the output: "cannot write --diff d.png: <why>" from
// "cannot write preview d.png: <why>" (a failed --flip-map is no "preview").
std::string outputError(const std::string& flag, const std::filesystem::path& path,
                        const std::string& error);

// Every case (one for two files). A case that cannot be read or compared carries its outcome
// and error; output files that cannot be written make the case Unreadable (exit code 4).
std::vector<ImageComparison> compareFiles(const CompareFilesRequest& request);

// Reads one image with all its channels. "" on success.
std::string loadComparisonImage(const std::filesystem::path& path, ChannelImage& out);

}  // namespace illum
