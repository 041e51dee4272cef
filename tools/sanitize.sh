#!/usr/bin/env bash
# The sanitizer job of CI (.ci/run, after tools/test.sh): an ASan+UBSan build with clang in its
# own directory (build-asan), of only what it runs: the unit tests of the modules that read
# untrusted input (core, scene, texture, film, shaders) and the fuzz regression replay, then
# each fuzz target of tests/fuzz on its seed corpus for ILLUM_FUZZ_SECONDS (60) seconds.
# Library bugs of OpenImageIO 2.4 are suppressed one by one (tools/sanitizers/*.supp); any other
# finding fails the job.
#
#   bash tools/sanitize.sh [BUILD_DIR]      (default build-asan)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
build="${1:-build-asan}"
seconds="${ILLUM_FUZZ_SECONDS:-60}"
start=$(date +%s)

bash tools/install-deps.sh
# -O1 -g1: line numbers in reports at a fraction of -O2 -g's compile time; no NDEBUG, so the
# asserts run too.
CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DILLUM_SANITIZE=address,undefined -DILLUM_BUILD_FUZZ=ON >/dev/null
tests=(illum_core_tests illum_scene_tests illum_fuzz_replay_tests illum_texture_tests
  illum_film_tests illum_shader_tests)
cmake --build "$build" --target "${tests[@]}" fuzz
built=$(date +%s)

supp="$root/tools/sanitizers"
# fast_unwind_on_malloc=0: allocations in libraries built without frame pointers (OIIO,
# libstdc++) get whole stacks, so a leak suppression matches the function it names.
export ASAN_OPTIONS="suppressions=$supp/asan.supp:detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1:fast_unwind_on_malloc=0"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --test-dir "$build" --output-on-failure -j2 \
  -L '^unit/(core|scene|fuzz_replay|texture|film|shaders)$'
tested=$(date +%s)

bash tools/fuzz.sh "$build" "$seconds"
end=$(date +%s)
echo "sanitize: build $((built - start)) s, tests $((tested - built)) s, fuzzing $((end - tested)) s," \
  "total $((end - start)) s"
