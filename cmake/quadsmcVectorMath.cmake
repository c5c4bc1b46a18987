# Building a target against glibc's vector math (QUADSMC_LIBMVEC, -lmvec) for one x86-64
# instruction set, when the compiler, the C library and this CPU allow it. Shipped with the package.
#
# quadsmc_use_vector_math(<target> <isa> <result-var>), <isa> one of
#   sse2    2-lane packs (simd::Pack<2>), the baseline of every x86-64 CPU
#   avx2    4-lane packs with FMA; one vehicle's laws and plant also take their three channels as
#           one pack (docs/design.md#channel-packs)
#   avx512  8-lane packs (AVX-512 F/DQ/VL/BW)
# <result-var> is set to TRUE or FALSE in the caller's scope.
#
# quadsmc_use_avx2_vector_math(<target> <result-var>) is quadsmc_use_vector_math(<target> avx2 ...).
include_guard(GLOBAL)
include(CheckCXXSourceRuns)

set(QUADSMC_ISA_FLAGS_sse2 "")
set(QUADSMC_ISA_FLAGS_avx2 -mavx2 -mfma)
set(QUADSMC_ISA_FLAGS_avx512 -mavx512f -mavx512dq -mavx512vl -mavx512bw -mavx2 -mfma)
# One libmvec function of each width, called and checked, so that the test also proves this CPU runs it.
set(QUADSMC_ISA_PROBE_sse2 "typedef double V __attribute__((vector_size(16)));
  extern \"C\" V _ZGVbN2v_exp(V); extern \"C\" V _ZGVbN2vv_atan2(V, V);
  int main() { V a = {0.1, 0.2}; V r = _ZGVbN2vv_atan2(_ZGVbN2v_exp(a), a); return r[0] > 0 ? 0 : 1; }")
set(QUADSMC_ISA_PROBE_avx2 "typedef double V __attribute__((vector_size(32)));
  extern \"C\" V _ZGVdN4v_exp(V); extern \"C\" V _ZGVdN4vv_atan2(V, V);
  int main() { V a = {0.1, 0.2, 0.3, 0.4}; V r = _ZGVdN4vv_atan2(_ZGVdN4v_exp(a), a); return r[0] > 0 ? 0 : 1; }")
set(QUADSMC_ISA_PROBE_avx512 "typedef double V __attribute__((vector_size(64)));
  extern \"C\" V _ZGVeN8v_exp(V); extern \"C\" V _ZGVeN8vv_atan2(V, V);
  int main() { V a = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8}; V r = _ZGVeN8vv_atan2(_ZGVeN8v_exp(a), a); return r[7] > 0 ? 0 : 1; }")

function(quadsmc_use_vector_math target isa result)
  if(NOT isa MATCHES "^(sse2|avx2|avx512)$")
    message(FATAL_ERROR "quadsmc_use_vector_math: isa must be sse2, avx2 or avx512 (got '${isa}')")
  endif()
  set(flags ${QUADSMC_ISA_FLAGS_${isa}})
  if(isa STREQUAL "avx2")
    set(cache_var QUADSMC_HAVE_AVX2_LIBMVEC)  # the name earlier releases cached
  else()
    string(TOUPPER "${isa}" upper)
    set(cache_var QUADSMC_HAVE_${upper}_LIBMVEC)
  endif()
  if(NOT DEFINED ${cache_var})
    list(JOIN flags " " CMAKE_REQUIRED_FLAGS)
    set(CMAKE_REQUIRED_LIBRARIES mvec m)
    check_cxx_source_runs("${QUADSMC_ISA_PROBE_${isa}}" ${cache_var})
  endif()
  if(${cache_var})
    target_compile_definitions(${target} PRIVATE QUADSMC_LIBMVEC)
    target_compile_options(${target} PRIVATE ${flags})
    target_link_libraries(${target} PRIVATE mvec m)
    set(${result} TRUE PARENT_SCOPE)
  else()
    set(${result} FALSE PARENT_SCOPE)
  endif()
endfunction()

function(quadsmc_use_avx2_vector_math target result)
  quadsmc_use_vector_math(${target} avx2 ok)
  set(${result} ${ok} PARENT_SCOPE)
endfunction()
