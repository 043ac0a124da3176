# Google Benchmark programs, run on demand (docs/BENCHMARKS.md): never part of ctest.
add_executable(core_bench core_bench.cpp)
target_link_libraries(core_bench PRIVATE bikestab::core benchmark::benchmark)
set_target_properties(core_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
bikestab_warnings(core_bench)
add_executable(multibody_bench multibody_bench.cpp)
target_link_libraries(multibody_bench PRIVATE bikestab::core benchmark::benchmark)
set_target_properties(multibody_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
bikestab_warnings(multibody_bench)
