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

# The same benchmarks built for AVX2 with glibc's vector math: one vehicle's terminal laws and
# plant then take their three channels as one pack (QUADSMC_CHANNEL_PACKS), as the Python
# module's AVX2 kernel does. Built only where the compiler, the C library and the CPU allow it.
add_executable(bench_step_avx2 bench_step.cpp)
target_link_libraries(bench_step_avx2 PRIVATE quadsmc::quadsmc benchmark::benchmark)
target_compile_options(bench_step_avx2 PRIVATE -Wall -Wextra)
quadsmc_use_avx2_vector_math(bench_step_avx2 have_packs)
if(NOT have_packs)
  set_target_properties(bench_step_avx2 PROPERTIES EXCLUDE_FROM_ALL TRUE)
endif()
