# C++ checks built against an installed quadsmc (find_package), as a C++ user would:
#   cmake -S tests/cpp -B build-cpp-tests -DCMAKE_PREFIX_PATH="$(python -m quadsmc --cmake-prefix)"
cmake_minimum_required(VERSION 3.18)
project(quadsmc_cpp_tests LANGUAGES CXX)

find_package(quadsmc 0.1 CONFIG REQUIRED)

set(strict -Wall -Wextra -Wpedantic -Werror)

# No heap allocation inside a control or integration step (counting global operator new).
add_executable(test_no_allocation test_no_allocation.cpp)
target_link_libraries(test_no_allocation PRIVATE quadsmc::quadsmc)
target_compile_options(test_no_allocation PRIVATE ${strict})

# The float instantiation compiles and tracks like the double one.
add_executable(test_float test_float.cpp)
target_link_libraries(test_float PRIVATE quadsmc::quadsmc)
target_compile_options(test_float PRIVATE ${strict})

# Controller and model headers as firmware builds them: no exceptions, no RTTI.
add_executable(test_firmware_flags test_firmware_flags.cpp)
target_link_libraries(test_firmware_flags PRIVATE quadsmc::quadsmc)
target_compile_options(test_firmware_flags PRIVATE ${strict} -fno-exceptions -fno-rtti)

# One vehicle's laws and plant with their channels as AVX2 packs (glibc libmvec), where the
# compiler, the C library and this CPU allow it; the test runner skips it otherwise.
add_executable(test_channel_packs test_channel_packs.cpp)
target_link_libraries(test_channel_packs PRIVATE quadsmc::quadsmc)
target_compile_options(test_channel_packs PRIVATE ${strict})
quadsmc_use_avx2_vector_math(test_channel_packs have_packs)
if(NOT have_packs)
  set_target_properties(test_channel_packs PROPERTIES EXCLUDE_FROM_ALL TRUE)
endif()

# Every metric of docs/methods.md#metrics recomputed from the logged samples of real runs.
add_executable(test_metrics test_metrics.cpp)
target_link_libraries(test_metrics PRIVATE quadsmc::quadsmc)
target_compile_options(test_metrics PRIVATE ${strict})

# The plant's RK4 step: shared stage sines, vehicle quotients made once, against textbook formulas.
add_executable(test_rk4_stages test_rk4_stages.cpp)
target_link_libraries(test_rk4_stages PRIVATE quadsmc::quadsmc)
target_compile_options(test_rk4_stages PRIVATE ${strict})

# The batch engine at each pack width, built for the instruction set of that width with glibc's
# vector math, against the scalar engine; a width this machine cannot run is not built.
foreach(isa_width sse2:2 avx2:4 avx512:8)
  string(REPLACE ":" ";" pair ${isa_width})
  list(GET pair 0 isa)
  list(GET pair 1 width)
  add_executable(test_batch_engine_${isa} test_batch_engine.cpp)
  target_link_libraries(test_batch_engine_${isa} PRIVATE quadsmc::quadsmc)
  target_compile_definitions(test_batch_engine_${isa} PRIVATE QUADSMC_TEST_WIDTH=${width})
  target_compile_options(test_batch_engine_${isa} PRIVATE ${strict})
  quadsmc_use_vector_math(test_batch_engine_${isa} ${isa} have_${isa})
  if(NOT have_${isa})
    set_target_properties(test_batch_engine_${isa} PROPERTIES EXCLUDE_FROM_ALL TRUE)
  endif()
endforeach()

# A flight build with one law compiled in (QUADSMC_LAWS, docs/embedding.md#law-set): the others are
# refused by validation, with the firmware's flags.
add_executable(test_law_set test_law_set.cpp)
target_link_libraries(test_law_set PRIVATE quadsmc::quadsmc)
target_compile_definitions(test_law_set PRIVATE QUADSMC_LAWS=1)
target_compile_options(test_law_set PRIVATE ${strict} -fno-exceptions -fno-rtti)
