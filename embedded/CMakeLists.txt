# The Cortex-M4F firmware (QEMU mps2-an386) and the footprint objects. Configure with the
# toolchain file and the generated inputs header (embedded/run.py does all of this):
#   cmake -S embedded -B build-m4 -DCMAKE_TOOLCHAIN_FILE=embedded/cortex-m4.cmake -DQUADSMC_INPUTS_DIR=DIR
cmake_minimum_required(VERSION 3.18)
project(quadsmc_firmware C CXX)

set(QUADSMC_ROOT ${CMAKE_CURRENT_LIST_DIR}/..)
set(QUADSMC_INPUTS_DIR "" CACHE PATH "folder holding inputs.h (embedded/make_inputs.py writes it)")
include(${CMAKE_CURRENT_LIST_DIR}/eigen.cmake)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_C_STANDARD 99)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE MinSizeRel)
endif()
# float everywhere, no heap in Eigen, no vectorisation the M4 does not have
add_compile_definitions(EIGEN_NO_MALLOC EIGEN_DONT_VECTORIZE EIGEN_DONT_ALIGN_STATICALLY)
add_compile_options(-Wall -Wextra -fstack-usage)

add_library(quadsmc_c STATIC ${QUADSMC_ROOT}/cpp/src/quadsmc_c.cpp)
target_include_directories(quadsmc_c PUBLIC ${QUADSMC_ROOT}/cpp/include SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR})

add_executable(firmware.elf startup.c semihost.c platform_m4.c firmware.c replay.c)
target_include_directories(firmware.elf PRIVATE ${QUADSMC_INPUTS_DIR} ${CMAKE_CURRENT_LIST_DIR})
target_link_libraries(firmware.elf PRIVATE quadsmc_c)
target_link_options(firmware.elf PRIVATE -T${CMAKE_CURRENT_LIST_DIR}/mps2_an386.ld -Wl,-Map=firmware.map -u _printf_float)

# The closed-loop firmware: the C API serving the host's plant in lock-step (docs/embedding.md).
add_executable(loop.elf startup.c semihost.c platform_m4.c loop_target.c loop.c)
target_include_directories(loop.elf PRIVATE ${CMAKE_CURRENT_LIST_DIR})
target_link_libraries(loop.elf PRIVATE quadsmc_c)
target_link_options(loop.elf PRIVATE -T${CMAKE_CURRENT_LIST_DIR}/mps2_an386.ld)

# Footprint: programs that link one piece of the controller each (see footprint.cpp), with the
# same flags, so that `size` minus the baseline's reports what that piece costs in flash and RAM.
foreach(piece none gftsmc ntsmc smc pid stsmc all gftsmc_only c_api estimator)
  add_executable(footprint_${piece}.elf startup.c semihost.c footprint.cpp)
  target_compile_definitions(footprint_${piece}.elf PRIVATE FOOTPRINT_LAW_${piece})
  target_link_libraries(footprint_${piece}.elf PRIVATE quadsmc_c)
  target_link_options(footprint_${piece}.elf PRIVATE -T${CMAKE_CURRENT_LIST_DIR}/mps2_an386.ld)
endforeach()
# the dual loop with GFTSMC alone compiled in (docs/embedding.md#law-set)
target_compile_definitions(footprint_gftsmc_only.elf PRIVATE QUADSMC_LAWS=1)
target_link_options(footprint_c_api.elf PRIVATE -u _printf_float)
target_link_options(footprint_estimator.elf PRIVATE -u _printf_float)
