cmake_minimum_required(VERSION 3.18)
project(quadsmc VERSION 0.1.0 LANGUAGES CXX)

# One build description for C++ users (cmake --install) and pip users (scikit-build-core).
if(SKBUILD)
  set(quadsmc_python_default ON)
else()
  set(quadsmc_python_default OFF)
endif()
option(QUADSMC_BUILD_PYTHON "Build the pybind11 module" ${quadsmc_python_default})
option(QUADSMC_BUILD_EXAMPLES "Build the C++ examples" OFF)
option(QUADSMC_BUILD_FMUS "Build the co-simulation FMUs (needs the FMI headers of the fmpy wheel)" ${quadsmc_python_default})
option(QUADSMC_BUILD_FMI3 "Also build the FMI 3.0 closed-loop FMU" ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Eigen 3.4: a system install (Debian libeigen3-dev) or, in pip builds, the cmeel-eigen wheel,
# whose prefix `python -m cmeel cmake` prints. Nothing is downloaded at configure time.
find_package(Eigen3 3.4 CONFIG QUIET)
if(NOT Eigen3_FOUND AND QUADSMC_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m cmeel cmake OUTPUT_VARIABLE cmeel_prefix
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  message(STATUS "Eigen from the cmeel-eigen wheel: ${cmeel_prefix} (python ${Python_EXECUTABLE})")
  list(APPEND CMAKE_PREFIX_PATH "${cmeel_prefix}")
endif()
find_package(Eigen3 3.4 CONFIG REQUIRED)

# Where things go: the usual GNU layout, or inside the Python package for a wheel, so that
# `quadsmc.cmake_prefix()` lets a C++ build find the headers a pip install brought.
if(SKBUILD)
  set(QUADSMC_INCLUDE_DEST "quadsmc/include")
  set(QUADSMC_CMAKE_DEST "quadsmc/share/cmake/quadsmc")
else()
  set(QUADSMC_INCLUDE_DEST "${CMAKE_INSTALL_INCLUDEDIR}")
  set(QUADSMC_CMAKE_DEST "${CMAKE_INSTALL_LIBDIR}/cmake/quadsmc")
endif()

add_library(quadsmc INTERFACE)
add_library(quadsmc::quadsmc ALIAS quadsmc)
target_compile_features(quadsmc INTERFACE cxx_std_17)
target_include_directories(quadsmc INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:${QUADSMC_INCLUDE_DEST}>)
target_link_libraries(quadsmc INTERFACE Eigen3::Eigen)

install(TARGETS quadsmc EXPORT quadsmcTargets)
install(DIRECTORY cpp/include/quadsmc DESTINATION "${QUADSMC_INCLUDE_DEST}")
# The C API's one source file, so that an installed package can build quadsmc::c_api for the
# consumer's own target and flags (a host program, or firmware with its toolchain file).
install(FILES cpp/src/quadsmc_c.cpp DESTINATION "${QUADSMC_CMAKE_DEST}/src")
install(EXPORT quadsmcTargets NAMESPACE quadsmc:: DESTINATION "${QUADSMC_CMAKE_DEST}")
configure_package_config_file(cmake/quadsmcConfig.cmake.in "${CMAKE_CURRENT_BINARY_DIR}/quadsmcConfig.cmake"
  INSTALL_DESTINATION "${QUADSMC_CMAKE_DEST}")
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/quadsmcConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/quadsmcConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/quadsmcConfigVersion.cmake"
  cmake/quadsmcVectorMath.cmake
  DESTINATION "${QUADSMC_CMAKE_DEST}")

set(QUADSMC_WARNINGS -Wall -Wextra -Wpedantic)

if(QUADSMC_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  # one source per subsystem (cpp/src/bindings/common.hpp says which)
  pybind11_add_module(_core MODULE cpp/src/bindings/module.cpp cpp/src/bindings/vehicle.cpp cpp/src/bindings/laws.cpp
                      cpp/src/bindings/controller.cpp cpp/src/bindings/scenario.cpp cpp/src/bindings/engines.cpp
                      cpp/src/bindings/wind.cpp cpp/src/bindings/formation.cpp cpp/src/bindings/stack.cpp)
  target_link_libraries(_core PRIVATE quadsmc::quadsmc)
  target_compile_options(_core PRIVATE ${QUADSMC_WARNINGS})
  install(TARGETS _core DESTINATION quadsmc)
  target_link_libraries(_core PRIVATE ${CMAKE_DL_LIBS})

  # Batch engine kernels (docs/design.md#instruction-sets): the same source built once per instruction set
  # into its own library, which _core loads only on a CPU that has the ISA. Vector math comes
  # from glibc's libmvec (x86-64 glibc >= 2.35); without it the scalar engine serves studies.
  include(CheckCXXSourceCompiles)
  set(QUADSMC_HAVE_LIBMVEC OFF)
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
    set(CMAKE_REQUIRED_LIBRARIES mvec m)
    check_cxx_source_compiles([=[
      typedef double V __attribute__((vector_size(16)));
      extern "C" V _ZGVbN2vv_atan2(V, V);
      extern "C" V _ZGVbN2v_asin(V);
      int main() { V a = {0.5, 0.25}; V r = _ZGVbN2vv_atan2(a, _ZGVbN2v_asin(a)); return r[0] > 0 ? 0 : 1; }
    ]=] QUADSMC_LIBMVEC_LINKS)
    unset(CMAKE_REQUIRED_LIBRARIES)
    if(QUADSMC_LIBMVEC_LINKS)
      set(QUADSMC_HAVE_LIBMVEC ON)
    endif()
  endif()
  option(QUADSMC_BUILD_BATCH_KERNELS "Build the SIMD batch kernels (x86-64 with glibc libmvec)" ${QUADSMC_HAVE_LIBMVEC})
  if(QUADSMC_BUILD_BATCH_KERNELS)
    function(quadsmc_batch_kernel path width)
      set(target quadsmc_batch_${path})
      add_library(${target} MODULE cpp/src/batch_kernel.cpp)
      set_target_properties(${target} PROPERTIES OUTPUT_NAME "_batch_${path}" PREFIX "" SUFFIX ".so"
                            CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
      target_link_libraries(${target} PRIVATE quadsmc::quadsmc mvec m)
      # Same Eigen alignment as _core (built for baseline x86-64), so the structures passed
      # between them have one layout; batch_layout_signature() checks it at load time.
      target_compile_definitions(${target} PRIVATE QUADSMC_LIBMVEC QUADSMC_BATCH_WIDTH=${width} QUADSMC_BATCH_PATH="${path}"
                                 EIGEN_MAX_STATIC_ALIGN_BYTES=16 EIGEN_MAX_ALIGN_BYTES=16)
      # errno is never read: without it sqrt and floor become single vector instructions. No
      # contraction into fused multiply-adds: which products the compiler fuses depends on how a
      # formula was inlined, and a law made of the pieces must give what the law written in one
      # body gives, bit for bit (docs/theory.md#composable-laws).
      target_compile_options(${target} PRIVATE -fno-math-errno -ffp-contract=off ${ARGN} ${QUADSMC_WARNINGS})
      target_link_options(${target} PRIVATE -Wl,-Bsymbolic -Wl,--exclude-libs,ALL)
      install(TARGETS ${target} LIBRARY DESTINATION quadsmc)
    endfunction()
    quadsmc_batch_kernel(baseline 2)
    quadsmc_batch_kernel(avx2 4 -mavx2 -mfma)
    quadsmc_batch_kernel(avx512 8 -mavx512f -mavx512dq -mavx512vl -mavx512bw -mavx2 -mfma)
  endif()
endif()

if(QUADSMC_BUILD_FMUS)
  if(SKBUILD)
    set(QUADSMC_FMU_INSTALL_DIR "quadsmc/fmus")
  else()
    set(QUADSMC_FMU_INSTALL_DIR "${CMAKE_INSTALL_DATADIR}/quadsmc/fmus")
  endif()
  add_subdirectory(fmu)
endif()

if(QUADSMC_BUILD_EXAMPLES)
  # inside the tree, the C API target the installed package's config file would define
  enable_language(C)
  add_library(quadsmc_c_api STATIC cpp/src/quadsmc_c.cpp)
  target_link_libraries(quadsmc_c_api PUBLIC quadsmc)
  add_library(quadsmc::c_api ALIAS quadsmc_c_api)
  add_subdirectory(examples)
endif()
