cmake_minimum_required(VERSION 3.25)
# idlc generates C, the rest is C++20: both languages are enabled (see shared FACTS.md).
project(armtrack VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ARMTRACK_WERROR "Treat warnings as errors" OFF)
option(ARMTRACK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ARMTRACK_UNIT_TESTS_ONLY "Build only the libraries and unit tests (used by the sanitizer build)" OFF)
option(ARMTRACK_FUZZ "Build only the libFuzzer targets of tests/fuzz and the libraries they need (clang)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

include(cmake/ArmtrackWarnings.cmake)
if(ARMTRACK_FUZZ)
  include(cmake/ArmtrackFuzz.cmake)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc video videoio calib3d highgui imgcodecs aruco)
find_package(SQLite3 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark QUIET)

enable_testing()

# Version string baked into SessionInfo and printed by every command.
configure_file(cmake/version.hpp.in ${CMAKE_BINARY_DIR}/generated/armtrack/version.hpp @ONLY)

# Libraries, one target per folder. Each folder's CMakeLists.txt says what it may link: that list is the
# rule (the estimator links Eigen and Ceres and nothing else).
add_subdirectory(idl)        # armtrack_idl: the generated DDS types
add_subdirectory(dds)        # armtrack_dds: RAII layer over the Cyclone C API
add_subdirectory(qos)        # armtrack_qos: every QoS decision
add_subdirectory(estimator)  # armtrack_estimator: the fusion math (Eigen + Ceres)
if(ARMTRACK_FUZZ)
  # The fusion math keeps its edge coverage but not libFuzzer's comparison tracing: in its Eigen
  # loops the tracing took 43 % of the dds_samples target's time (perf), and a comparison of loop
  # indices or of doubles is no magic value for the fuzzer to solve (the converters and gates that
  # read the samples, in live/, keep it).
  target_compile_options(armtrack_estimator PRIVATE -fno-sanitize-coverage=trace-cmp)
endif()

# Folders added by the areas that grow on the foundation (vision, imu, store, ...): each one with a
# CMakeLists.txt is built, in a fixed order so that libraries come before their users.
set(ARMTRACK_LIBRARY_DIRS io vision imu store live net link portal)
if(ARMTRACK_FUZZ)
  set(ARMTRACK_LIBRARY_DIRS io imu store live)  # what the fuzz targets read with
endif()
foreach(dir ${ARMTRACK_LIBRARY_DIRS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# Executables: every sub-folder of nodes/, tools/ and bench/ that has a CMakeLists.txt.
macro(armtrack_add_children parent)
  file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/${parent}
       ${CMAKE_CURRENT_SOURCE_DIR}/${parent}/*)
  list(SORT children)
  foreach(child ${children})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${parent}/${child}/CMakeLists.txt)
      add_subdirectory(${parent}/${child})
    endif()
  endforeach()
endmacro()

if(ARMTRACK_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()
if(NOT ARMTRACK_UNIT_TESTS_ONLY)
  armtrack_add_children(nodes)
  armtrack_add_children(tools)
  armtrack_add_children(bench)
endif()
add_subdirectory(tests)
