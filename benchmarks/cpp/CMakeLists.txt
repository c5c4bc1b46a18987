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

# The batch engine per vehicle-step, one program per pack width with that width's instruction set
# and glibc's vector math; a width this machine cannot run is not built.
foreach(isa_width sse2:2 avx2:4 avx512:8)
  string(REPLACE ":" ";" pair ${isa_width})
  list(GET pair 0 isa)
  list(GET pair 1 width)
  add_executable(bench_batch_${isa} bench_batch.cpp)
  target_link_libraries(bench_batch_${isa} PRIVATE quadsmc::quadsmc benchmark::benchmark)
  target_compile_definitions(bench_batch_${isa} PRIVATE QUADSMC_BENCH_WIDTH=${width})
  target_compile_options(bench_batch_${isa} PRIVATE -Wall -Wextra -fno-math-errno)
  quadsmc_use_vector_math(bench_batch_${isa} ${isa} have_${isa})
  if(NOT have_${isa})
    set_target_properties(bench_batch_${isa} PROPERTIES EXCLUDE_FROM_ALL TRUE)
  endif()
endforeach()
