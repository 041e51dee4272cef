#!/usr/bin/env bash
# Quick start, step 2: build everything (Release) and run the whole test suite with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build
ctest --test-dir build --output-on-failure -j2 "$@"
