# C++ micro-benchmarks (Google Benchmark, Debian libbenchmark-dev), built against an installed
# quadsmc like any C++ user:
#   cmake -S benchmarks/cpp -B build-bench -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$(python -m quadsmc --cmake-prefix)"
cmake_minimum_required(VERSION 3.18)
project(quadsmc_benchmarks LANGUAGES CXX)
find_package(quadsmc 0.1 CONFIG REQUIRED)
find_package(benchmark CONFIG REQUIRED)
add_executable(bench_step bench_step.cpp)
target_link_libraries(bench_step PRIVATE quadsmc::quadsmc benchmark::benchmark)
target_compile_options(bench_step PRIVATE -Wall -Wextra)
