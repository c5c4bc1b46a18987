# quadsmc_use_avx2_vector_math(<target> <result-var>): builds <target> for AVX2 + FMA with glibc's
# vector math (QUADSMC_LIBMVEC, -lmvec), so that one vehicle's laws and plant take their channels
# as packs (docs/theory.md §12.4), when the compiler, the C library and this CPU allow it.
# <result-var> is set to TRUE or FALSE in the caller's scope. Shipped with the package.
include_guard(GLOBAL)
include(CheckCXXSourceRuns)

function(quadsmc_use_avx2_vector_math target result)
  if(NOT DEFINED QUADSMC_HAVE_AVX2_LIBMVEC)
    set(CMAKE_REQUIRED_FLAGS "-mavx2 -mfma")
    set(CMAKE_REQUIRED_LIBRARIES mvec m)
    check_cxx_source_runs([=[
      typedef double V __attribute__((vector_size(32)));
      extern "C" V _ZGVdN4v_exp(V);
      extern "C" V _ZGVdN4vv_atan2(V, V);
      int main() { V a = {0.1, 0.2, 0.3, 0.4}; V r = _ZGVdN4vv_atan2(_ZGVdN4v_exp(a), a); return r[0] > 0 ? 0 : 1; }
    ]=] QUADSMC_HAVE_AVX2_LIBMVEC)
  endif()
  if(QUADSMC_HAVE_AVX2_LIBMVEC)
    target_compile_definitions(${target} PRIVATE QUADSMC_LIBMVEC)
    target_compile_options(${target} PRIVATE -mavx2 -mfma)
    target_link_libraries(${target} PRIVATE mvec m)
    set(${result} TRUE PARENT_SCOPE)
  else()
    set(${result} FALSE PARENT_SCOPE)
  endif()
endfunction()
