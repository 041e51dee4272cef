#!/usr/bin/env bash
# Quick start, step 1: install dependencies, build a Release illum in build/, and render the
# default scene to out/cornell-box.exr with a PNG preview.
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build --target illum
mkdir -p out
build/bin/illum render scenes/cornell-box/cornell-box.toml -o out/cornell-box.exr \
  --preview out/cornell-box.png
echo "illum: built build/bin/illum; rendered out/cornell-box.exr and out/cornell-box.png"
