# Google Benchmark programs (Debian libbenchmark-dev). Not part of the tests:
#   cmake -S . -B build/bench -DTAYLORIK_BUILD_BENCHMARKS=ON && cmake --build build/bench
#   build/bench/benchmarks/taylorik_benchmarks
find_package(benchmark REQUIRED)
add_executable(taylorik_benchmarks bench_core.cpp)
target_link_libraries(taylorik_benchmarks PRIVATE taylorik::taylorik benchmark::benchmark_main)
# cpp/src: the loop's small Cholesky is timed on its own
target_include_directories(taylorik_benchmarks PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/cpp/src)
target_compile_definitions(taylorik_benchmarks PRIVATE TAYLORIK_URDF_DIR="${PROJECT_SOURCE_DIR}/urdf")
