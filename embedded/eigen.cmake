# Eigen for the embedded and host builds: -DEIGEN3_INCLUDE_DIR, $EIGEN3_INCLUDE_DIR, or the system's.
find_path(EIGEN3_INCLUDE_DIR Eigen/Core PATH_SUFFIXES eigen3 HINTS ${EIGEN3_INCLUDE_DIR} ENV EIGEN3_INCLUDE_DIR
          PATHS /usr/include /usr/local/include NO_CMAKE_FIND_ROOT_PATH)
if(NOT EIGEN3_INCLUDE_DIR)
  message(FATAL_ERROR "Eigen not found: apt-get install libeigen3-dev, or -DEIGEN3_INCLUDE_DIR=<cmeel-eigen include dir>")
endif()
