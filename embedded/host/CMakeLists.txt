# Host builds of the firmware's replay, for comparison with the target: the same C code and C API
# in float (host_float), and the C++ headers in double (host_double).
cmake_minimum_required(VERSION 3.18)
project(quadsmc_firmware_host C CXX)
set(QUADSMC_ROOT ${CMAKE_CURRENT_LIST_DIR}/../..)
set(QUADSMC_INPUTS_DIR "" CACHE PATH "folder holding inputs.h")
include(${CMAKE_CURRENT_LIST_DIR}/../eigen.cmake)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_C_STANDARD 99)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Werror)

add_executable(host_float host_main.c ../replay.c ${QUADSMC_ROOT}/cpp/src/quadsmc_c.cpp)
target_include_directories(host_float PRIVATE ${QUADSMC_INPUTS_DIR} ${CMAKE_CURRENT_LIST_DIR}/.. ${QUADSMC_ROOT}/cpp/include)
target_include_directories(host_float SYSTEM PRIVATE ${EIGEN3_INCLUDE_DIR})
target_link_libraries(host_float PRIVATE m)

add_executable(host_double host_double.cpp)
target_include_directories(host_double PRIVATE ${QUADSMC_INPUTS_DIR} ${QUADSMC_ROOT}/cpp/include)
target_include_directories(host_double SYSTEM PRIVATE ${EIGEN3_INCLUDE_DIR})

# The C API from a plain C99 program: configuration errors, statuses, no heap.
add_executable(test_c_api test_c_api.c ${QUADSMC_ROOT}/cpp/src/quadsmc_c.cpp)
target_include_directories(test_c_api PRIVATE ${QUADSMC_ROOT}/cpp/include)
target_include_directories(test_c_api SYSTEM PRIVATE ${EIGEN3_INCLUDE_DIR})
target_compile_options(test_c_api PRIVATE $<$<COMPILE_LANGUAGE:C>:-pedantic -std=c99>)
target_link_libraries(test_c_api PRIVATE m)

# The closed-loop protocol (../loop.c) on the host in float, stdin/stdout for the semihosting console.
add_executable(loop_host loop_host.c ../loop.c ${QUADSMC_ROOT}/cpp/src/quadsmc_c.cpp)
target_include_directories(loop_host PRIVATE ${CMAKE_CURRENT_LIST_DIR}/.. ${QUADSMC_ROOT}/cpp/include)
target_include_directories(loop_host SYSTEM PRIVATE ${EIGEN3_INCLUDE_DIR})
target_link_libraries(loop_host PRIVATE m)
