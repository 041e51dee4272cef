find_package(GTest REQUIRED)
find_package(EXPAT REQUIRED)  # the CLI tests parse `illum compare --junit` output
include(GoogleTest)

# One test executable per folder; every *.cpp in it is a GoogleTest file.
function(illum_test_dir name dir)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT _srcs)
    return()
  endif()
  add_executable(${name} ${_srcs})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(${name} PRIVATE
    ILLUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ILLUM_BINARY="${PROJECT_BINARY_DIR}/bin/illum")
  # Executables that render through illum_app_lib load the imaging module from the build tree.
  add_dependencies(${name} illum_imaging)
  set(_props LABELS "${dir}")
  if(dir STREQUAL "farm")
    # One at a time on the cluster (a test waits for its own tasks to run), bounded in time.
    # Its jobs keep both cores busy beside ctest's own count, so it takes two slots: timed
    # tests never run next to it.
    list(APPEND _props RESOURCE_LOCK slurm_cluster PROCESSORS 2 TIMEOUT 300)
  endif()
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    PROPERTIES ${_props} DISCOVERY_TIMEOUT 60)
endfunction()

illum_test_dir(illum_core_tests unit/core illum_core)
illum_test_dir(illum_scene_tests unit/scene illum_scene)
illum_test_dir(illum_film_tests unit/film illum_film illum_preview illum_color)
illum_test_dir(illum_texture_tests unit/texture illum_texture)
illum_test_dir(illum_shader_tests unit/shaders illum_shaders)
illum_test_dir(illum_app_tests unit/app illum_app_lib)
illum_test_dir(illum_lookdev_tests unit/lookdev illum_app_lib)
illum_test_dir(illum_accel_tests unit/accel illum_app_lib)
illum_test_dir(illum_statistical_tests statistical illum_app_lib PkgConfig::OIIO)
illum_test_dir(illum_golden_tests golden illum_app_lib)
illum_test_dir(illum_cli_tests cli illum_app_lib EXPAT::EXPAT)
# The fuzz targets' regression inputs (tests/fuzz/regressions) through their entry points.
illum_test_dir(illum_fuzz_replay_tests unit/fuzz_replay illum_scene)
target_sources(illum_fuzz_replay_tests PRIVATE fuzz/fuzz_support.cpp fuzz/fuzz_obj.cpp
  fuzz/fuzz_mtl.cpp fuzz/fuzz_texture_options.cpp fuzz/fuzz_rfl.cpp fuzz/fuzz_scene_file.cpp
  fuzz/fuzz_scene_folder.cpp)
target_include_directories(illum_fuzz_replay_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
target_compile_definitions(illum_fuzz_replay_tests PRIVATE ILLUM_FUZZ_NO_MAIN)
# Label `farm`: against a real Slurm cluster (tools/slurm-local.sh), skipped without one.
illum_test_dir(illum_farm_tests farm illum_app_lib)
target_include_directories(illum_farm_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)

foreach(_t illum_cli_tests illum_accel_tests illum_farm_tests)
  if(TARGET ${_t})
    add_dependencies(${_t} illum)
  endif()
endforeach()
