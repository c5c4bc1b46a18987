# Builds the examples, either inside the quadsmc tree or standalone against an installed quadsmc:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH="$(python -m quadsmc --cmake-prefix)"
cmake_minimum_required(VERSION 3.18)
project(quadsmc_examples LANGUAGES C CXX)

# A control loop at -O0 runs about 50x slower; build optimised unless asked otherwise.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

if(NOT TARGET quadsmc::quadsmc)
  find_package(quadsmc 0.1 CONFIG REQUIRED)
endif()

add_executable(01_paper_scenario 01_paper_scenario.cpp)
target_link_libraries(01_paper_scenario PRIVATE quadsmc::quadsmc)
target_compile_options(01_paper_scenario PRIVATE -Wall -Wextra -Wpedantic)

# The C API from C99, through the installed package's quadsmc::c_api.
add_executable(02_c_api 02_c_api.c)
target_link_libraries(02_c_api PRIVATE quadsmc::c_api)
set_target_properties(02_c_api PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_compile_options(02_c_api PRIVATE $<$<COMPILE_LANGUAGE:C>:-Wall -Wextra -pedantic>)

# A user's own law in the library's dual loop, scalar and batch engine (docs/extending.md).
add_executable(03_user_law 03_user_law.cpp)
target_link_libraries(03_user_law PRIVATE quadsmc::quadsmc)
target_compile_options(03_user_law PRIVATE -Wall -Wextra -Wpedantic)
