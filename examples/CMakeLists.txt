# Builds the examples, either inside the quadsmc tree or standalone against an installed quadsmc:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH="$(python -m quadsmc --cmake-prefix)"
cmake_minimum_required(VERSION 3.18)
project(quadsmc_examples LANGUAGES CXX)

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
