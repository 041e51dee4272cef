cmake_minimum_required(VERSION 3.20)
project(illum VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ILLUM_BUILD_TESTS "Build the test suite" ON)
option(ILLUM_BUILD_BENCH "Build the benchmarks in bench/" OFF)
# Reliability (issue #11): sanitizer builds and the fuzz targets of tests/fuzz (tools/sanitize.sh
# builds both; see tests/fuzz/README.md).
set(ILLUM_SANITIZE "" CACHE STRING "Sanitizers for every target (-fsanitize=...), e.g. address,undefined")
option(ILLUM_BUILD_FUZZ "Build the libFuzzer targets in tests/fuzz (clang, with ILLUM_SANITIZE)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Determinism (docs/DESIGN.md §7): no fast-math, no FMA contraction, no native ISA, so the same
# binary gives the same bits whatever the thread count, and builds agree across machines. These
# apply to every target, tests and benchmarks included. -fno-math-errno only drops errno from
# the math functions: sqrt is then one instruction (no check and libm call on negative input),
# and lane-wise loops of it vectorise; IEEE results are the same.
add_compile_options(-ffp-contract=off -fno-fast-math -fno-math-errno)

# Warnings: linked (PRIVATE) by each of our targets, so they reach no one else's code.
add_library(illum_warnings INTERFACE)
# -Wno-psabi: GCC notes that core/simd.h's 32-byte vectors would pass differently with AVX; every
# function taking or returning them is forced inline, so no call ever passes one.
target_compile_options(illum_warnings INTERFACE -Wall -Wextra -Wno-unused-parameter -Wno-psabi)

if(ILLUM_SANITIZE)
  # Every finding stops the process (UBSan would otherwise print and go on), so a test or fuzz
  # run cannot pass over one.
  add_compile_options(-fsanitize=${ILLUM_SANITIZE} -fno-sanitize-recover=all
    -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${ILLUM_SANITIZE})
endif()
if(ILLUM_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ILLUM_BUILD_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(NOT ILLUM_SANITIZE)
    message(FATAL_ERROR "ILLUM_BUILD_FUZZ needs ILLUM_SANITIZE (e.g. address,undefined): the "
      "sanitizer runtime carries the coverage callbacks of every instrumented target")
  endif()
  # Coverage feedback from all of our code; only the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(cmake/Dependencies.cmake)

add_subdirectory(src)

if(ILLUM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ILLUM_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(ILLUM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
