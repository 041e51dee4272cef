# Benchmarks: not part of ctest. Configure with -DILLUM_BUILD_BENCH=ON; see bench/README.md.
add_executable(illum_bench_load load_bench.cpp)
target_link_libraries(illum_bench_load PRIVATE illum_app_lib illum_warnings)
set_target_properties(illum_bench_load PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(illum_ray_replay ray_replay.cpp)
target_link_libraries(illum_ray_replay PRIVATE illum_app_lib embree illum_warnings)
set_target_properties(illum_ray_replay PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
