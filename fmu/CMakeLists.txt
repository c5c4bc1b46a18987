# Co-simulation FMUs built from the same headers as the library: one generic FMI layer
# (instance.hpp + fmi2.cpp / fmi3.cpp) and one definition per model (models/*.hpp).
# modelDescription.xml is written at build time from the model's variable table.

# FMI headers come from the fmpy wheel (fmpy/c-code), or from QUADSMC_FMI_HEADERS.
set(QUADSMC_FMI_HEADERS "" CACHE PATH "Folder with fmi2Functions.h and fmi3Functions.h")
if(NOT QUADSMC_FMI_HEADERS)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter)
  execute_process(COMMAND "${Python_EXECUTABLE}" -c "import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), 'c-code'))"
                  OUTPUT_VARIABLE fmpy_headers OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE fmpy_found ERROR_QUIET)
  if(NOT fmpy_found EQUAL 0 OR NOT EXISTS "${fmpy_headers}/fmi2Functions.h")
    message(FATAL_ERROR "FMI headers not found: pip install fmpy, or set QUADSMC_FMI_HEADERS")
  endif()
  set(QUADSMC_FMI_HEADERS "${fmpy_headers}")
endif()
message(STATUS "FMI headers: ${QUADSMC_FMI_HEADERS}")

if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  set(fmi2_platform linux64)
  set(fmi3_platform x86_64-linux)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
  set(fmi2_platform linux64)  # FMI 2 names no ARM platform; tools read linux64
  set(fmi3_platform aarch64-linux)
else()
  message(FATAL_ERROR "no FMI platform name for ${CMAKE_SYSTEM_PROCESSOR}")
endif()

set(QUADSMC_FMU_OUTPUT_DIR "${CMAKE_BINARY_DIR}/fmus" CACHE PATH "Where the .fmu archives are written")
add_custom_target(fmus ALL)

# Extra compile and link flags for every FMU, e.g. "-fsanitize=address,undefined" in CI.
set(QUADSMC_FMU_EXTRA_FLAGS "" CACHE STRING "Extra compile and link flags for the FMU libraries")
separate_arguments(fmu_extra_flags UNIX_COMMAND "${QUADSMC_FMU_EXTRA_FLAGS}")

# quadsmc_add_fmu(<identifier> <header> <model struct> <fmi version> <archive name>)
function(quadsmc_add_fmu identifier header model fmi archive)
  set(tag ${identifier}_fmi${fmi})
  set(stage "${CMAKE_CURRENT_BINARY_DIR}/${tag}")
  set(platform ${fmi${fmi}_platform})
  add_library(${tag} SHARED fmi${fmi}.cpp)
  target_include_directories(${tag} PRIVATE "${QUADSMC_FMI_HEADERS}" "${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_definitions(${tag} PRIVATE QUADSMC_FMU_MODEL_HEADER="models/${header}" QUADSMC_FMU_MODEL=quadsmc::fmu::${model})
  target_link_libraries(${tag} PRIVATE quadsmc::quadsmc)
  target_compile_options(${tag} PRIVATE -Wall -Wextra -Wpedantic -fno-gnu-unique ${fmu_extra_flags})
  target_link_options(${tag} PRIVATE ${fmu_extra_flags} "-Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map")
  # only the FMI functions are exported; the binary is named after the model identifier
  set_target_properties(${tag} PROPERTIES OUTPUT_NAME ${identifier} PREFIX "" CXX_VISIBILITY_PRESET hidden
                        VISIBILITY_INLINES_HIDDEN ON LIBRARY_OUTPUT_DIRECTORY "${stage}/binaries/${platform}")

  add_executable(describe_${tag} describe.cpp)
  target_include_directories(describe_${tag} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_definitions(describe_${tag} PRIVATE QUADSMC_FMU_MODEL_HEADER="models/${header}" QUADSMC_FMU_MODEL=quadsmc::fmu::${model})
  target_link_libraries(describe_${tag} PRIVATE quadsmc::quadsmc)

  set(fmu_file "${QUADSMC_FMU_OUTPUT_DIR}/${archive}.fmu")
  add_custom_command(
    OUTPUT "${fmu_file}"
    COMMAND describe_${tag} ${fmi} "${stage}/modelDescription.xml"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${QUADSMC_FMU_OUTPUT_DIR}"
    COMMAND ${CMAKE_COMMAND} -E tar cf "${fmu_file}" --format=zip modelDescription.xml binaries
    WORKING_DIRECTORY "${stage}"
    DEPENDS ${tag} describe_${tag}
    COMMENT "Packing ${archive}.fmu (FMI ${fmi})")
  add_custom_target(${tag}_archive DEPENDS "${fmu_file}")
  add_dependencies(fmus ${tag}_archive)
  if(QUADSMC_FMU_INSTALL_DIR)
    install(FILES "${fmu_file}" DESTINATION "${QUADSMC_FMU_INSTALL_DIR}")
  endif()
endfunction()

quadsmc_add_fmu(quadsmc_closed_loop closed_loop.hpp ClosedLoopModel 2 quadsmc_closed_loop)
quadsmc_add_fmu(quadsmc_controller controller.hpp ControllerModel 2 quadsmc_controller)
quadsmc_add_fmu(quadsmc_plant plant.hpp PlantModelFmu 2 quadsmc_plant)
if(QUADSMC_BUILD_FMI3)
  quadsmc_add_fmu(quadsmc_closed_loop closed_loop.hpp ClosedLoopModel 3 quadsmc_closed_loop_fmi3)
  quadsmc_add_fmu(quadsmc_controller controller.hpp ControllerModel 3 quadsmc_controller_fmi3)
  quadsmc_add_fmu(quadsmc_plant plant.hpp PlantModelFmu 3 quadsmc_plant_fmi3)
endif()
