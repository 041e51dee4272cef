find_package(GTest REQUIRED)
find_package(EXPAT REQUIRED)  # the CLI tests parse `illum compare --junit` output
include(GoogleTest)

# One test executable per folder of tests/ (the folders mirror src/ and shaders/), its
# GoogleTest files listed: illum_tests(<target> <folder> SOURCES <files> LIBS <libraries>).
function(illum_tests name dir)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  list(TRANSFORM T_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/)
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main illum_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(${name} PRIVATE
    ILLUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ILLUM_BINARY="${PROJECT_BINARY_DIR}/bin/illum")
  # Executables that render through illum_app_lib load the imaging module from the build tree.
  add_dependencies(${name} illum_imaging illum_display)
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

illum_tests(illum_core_tests unit/core
  SOURCES diagnostics_test.cpp json_test.cpp mapped_file_test.cpp sampler_test.cpp simd_test.cpp
    warp_test.cpp
  LIBS illum_core)
illum_tests(illum_scene_tests unit/scene
  SOURCES freeform_test.cpp mesh_builder_test.cpp mesh_layout_test.cpp model_call_test.cpp model_loader_test.cpp
    mtl_parser_test.cpp fuzz_findings_test.cpp obj_call_test.cpp obj_count_mode_test.cpp obj_fast_path_test.cpp
    obj_parser_test.cpp quoting_test.cpp scene_file_test.cpp spectral_test.cpp
    triangulate_test.cpp
  LIBS illum_scene)
illum_tests(illum_lights_tests unit/lights SOURCES distribution_test.cpp environment_test.cpp
            light_selection_test.cpp
  LIBS illum_lights)
illum_tests(illum_color_tests unit/color SOURCES ocio_config_test.cpp LIBS illum_color)
illum_tests(illum_film_tests unit/film
  SOURCES compare_test.cpp exr_io_test.cpp film_test.cpp flip_test.cpp preview_test.cpp
    statistical_test_test.cpp text_test.cpp
  LIBS illum_film illum_preview illum_color illum_text)
illum_tests(illum_texture_tests unit/texture
  SOURCES damaged_images_test.cpp displacement_test.cpp textures_test.cpp
  LIBS illum_texture)
illum_tests(illum_shader_tests unit/shaders
  SOURCES bump_reflection_test.cpp dielectric_test.cpp lobe_sampling_test.cpp principled_test.cpp
    texture_mapping_test.cpp
  LIBS illum_shaders)
illum_tests(illum_app_tests unit/app
  SOURCES farm_scripts_test.cpp progress_test.cpp render_parts_test.cpp scene_setup_test.cpp
    shell_quote_test.cpp
  LIBS illum_app_lib)
illum_tests(illum_lookdev_tests unit/lookdev SOURCES shader_ball_test.cpp stage_camera_test.cpp
  sweep_sheet_test.cpp
  LIBS illum_app_lib)
illum_tests(illum_accel_tests unit/accel SOURCES hit_refinement_test.cpp triangle_corners_test.cpp ray_packets_test.cpp ray_recorder_test.cpp ray_scene_test.cpp
  LIBS illum_app_lib)
illum_tests(illum_statistical_tests statistical
  SOURCES analytic_scenes_test.cpp aov_test.cpp determinism_test.cpp first_contact_test.cpp
    illum_models_test.cpp kernel_lobes_test.cpp lights_test.cpp pbr_policies_test.cpp
    texture_maps_test.cpp
  LIBS illum_app_lib PkgConfig::OIIO)
illum_tests(illum_golden_tests golden SOURCES golden_test.cpp lookdev_sheet_test.cpp
  LIBS illum_app_lib)
illum_tests(illum_cli_tests cli
  SOURCES cli_test.cpp compare_cli_test.cpp farm_cli_test.cpp first_contact_test.cpp
    info_json_test.cpp lookdev_cli_test.cpp render_control_test.cpp test_command_test.cpp
  LIBS illum_app_lib EXPAT::EXPAT)
# The fuzz targets' regression inputs (tests/fuzz/regressions) through their entry points.
illum_tests(illum_fuzz_replay_tests unit/fuzz_replay SOURCES fuzz_replay_test.cpp
  LIBS illum_scene)
target_sources(illum_fuzz_replay_tests PRIVATE fuzz/fuzz_support.cpp fuzz/fuzz_obj.cpp
  fuzz/fuzz_mtl.cpp fuzz/fuzz_texture_options.cpp fuzz/fuzz_rfl.cpp fuzz/fuzz_scene_file.cpp
  fuzz/fuzz_scene_folder.cpp)
target_include_directories(illum_fuzz_replay_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
target_compile_definitions(illum_fuzz_replay_tests PRIVATE ILLUM_FUZZ_NO_MAIN)
# Label `farm`: against a real Slurm cluster (tools/slurm-local.sh), skipped without one.
illum_tests(illum_farm_tests farm SOURCES farm_test.cpp LIBS illum_app_lib)
target_include_directories(illum_farm_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_include_directories(illum_golden_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)

foreach(_t illum_cli_tests illum_accel_tests illum_farm_tests illum_golden_tests)
  add_dependencies(${_t} illum)
endforeach()
