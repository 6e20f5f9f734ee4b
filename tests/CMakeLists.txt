# Tests: GoogleTest through CTest, each with a timeout. Every test process runs with the loopback-only
# Cyclone config (config/cyclonedds-loopback.xml), never the machine's default interface.
include(GoogleTest)
# Another loopback-only file with another <Domain Id> lets two checkouts run their DDS tests side by
# side on one machine without seeing each other's participants.
set(ARMTRACK_TEST_DDS_CONFIG "${PROJECT_SOURCE_DIR}/config/cyclonedds-loopback.xml" CACHE FILEPATH
    "Cyclone DDS configuration every test runs with (loopback only)")
set(ARMTRACK_LOOPBACK_URI "file://${ARMTRACK_TEST_DDS_CONFIG}")
# For tests added with add_test() (set_tests_properties takes this list as it is).
set(ARMTRACK_TEST_ENV "CYCLONEDDS_URI=${ARMTRACK_LOOPBACK_URI};ARMTRACK_SOURCE_DIR=${PROJECT_SOURCE_DIR};ARMTRACK_BIN_DIR=${CMAKE_RUNTIME_OUTPUT_DIRECTORY};ARMTRACK_SHARED_DIR=${PROJECT_SOURCE_DIR}/../shared")

# armtrack_add_gtest(NAME name SOURCES ... LIBS ... [TIMEOUT s]): one gtest executable, its tests
# discovered into CTest with the test environment and a per-test timeout (default 120 s).
function(armtrack_add_gtest)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  add_executable(${T_NAME} ${T_SOURCES} ${PROJECT_SOURCE_DIR}/tests/common/test_env.cpp)
  target_compile_definitions(${T_NAME} PRIVATE
    ARMTRACK_TEST_CYCLONEDDS_URI="${ARMTRACK_LOOPBACK_URI}" ARMTRACK_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ARMTRACK_TEST_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}" ARMTRACK_TEST_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest_main Threads::Threads)
  armtrack_warnings(${T_NAME})
  set_target_properties(${T_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT ${T_TIMEOUT} ENVIRONMENT "CYCLONEDDS_URI=${ARMTRACK_LOOPBACK_URI}")
endfunction()

macro(armtrack_add_test_dirs parent)
  file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/${parent}
       ${CMAKE_CURRENT_SOURCE_DIR}/${parent}/*)
  list(SORT children)
  foreach(child ${children})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${parent}/${child}/CMakeLists.txt)
      add_subdirectory(${parent}/${child})
    endif()
  endforeach()
endmacro()

armtrack_add_test_dirs(unit)
add_subdirectory(fuzz)  # the fuzz harnesses replaying their seeds and regressions
if(NOT ARMTRACK_UNIT_TESTS_ONLY)
  armtrack_add_test_dirs(integration)
endif()
