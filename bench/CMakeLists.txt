# Benchmarks: not part of ctest. Configure with -DILLUM_BUILD_BENCH=ON; see bench/README.md.
add_executable(illum_bench_load load_bench.cpp)
target_link_libraries(illum_bench_load PRIVATE illum_app_lib)
set_target_properties(illum_bench_load PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
