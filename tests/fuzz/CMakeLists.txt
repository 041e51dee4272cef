# libFuzzer targets (tests/fuzz/README.md): built with -DILLUM_BUILD_FUZZ=ON by clang, with
# sanitizers (ILLUM_SANITIZE). Each target is one file here plus fuzz_support.cpp; the library
# code they reach is instrumented for coverage by the top-level CMakeLists.txt.
set(ILLUM_FUZZ_TARGETS obj mtl texture_options rfl scene_file scene_folder)

add_library(illum_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(illum_fuzz_support PUBLIC illum_scene)
target_include_directories(illum_fuzz_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

set(_fuzz_bins)
foreach(_t ${ILLUM_FUZZ_TARGETS})
  add_executable(fuzz_${_t} fuzz_${_t}.cpp)
  target_link_libraries(fuzz_${_t} PRIVATE illum_fuzz_support)
  target_link_options(fuzz_${_t} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${_t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  list(APPEND _fuzz_bins fuzz_${_t})
endforeach()

# Seed corpora, gathered from scenes/ and the tests' literals into build/fuzz/corpus/<target>.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_custom_target(fuzz_corpus
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${PROJECT_BINARY_DIR}/fuzz/corpus
  COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/fuzz-corpus.py
    ${PROJECT_BINARY_DIR}/fuzz/corpus
  COMMENT "Gathering the fuzz seed corpora" VERBATIM)
add_custom_target(fuzz DEPENDS ${_fuzz_bins} fuzz_corpus)
