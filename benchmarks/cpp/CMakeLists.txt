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
include(CheckCXXSourceRuns)
set(CMAKE_REQUIRED_FLAGS "-mavx2 -mfma")
set(CMAKE_REQUIRED_LIBRARIES mvec m)
check_cxx_source_runs([=[
  typedef double V __attribute__((vector_size(32)));
  extern "C" V _ZGVdN4v_exp(V);
  int main() { V a = {0.1, 0.2, 0.3, 0.4}; return _ZGVdN4v_exp(a)[0] > 1 ? 0 : 1; }
]=] QUADSMC_BENCH_HAVE_AVX2_LIBMVEC)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LIBRARIES)
if(QUADSMC_BENCH_HAVE_AVX2_LIBMVEC)
  add_executable(bench_step_avx2 bench_step.cpp)
  target_link_libraries(bench_step_avx2 PRIVATE quadsmc::quadsmc benchmark::benchmark mvec m)
  target_compile_definitions(bench_step_avx2 PRIVATE QUADSMC_LIBMVEC)
  target_compile_options(bench_step_avx2 PRIVATE -Wall -Wextra -mavx2 -mfma)
endif()
