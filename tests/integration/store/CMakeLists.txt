armtrack_add_gtest(NAME store_integration_tests
  SOURCES test_crash.cpp test_disk_errors.cpp test_cli.cpp
  LIBS armtrack_store
  TIMEOUT 180)
target_include_directories(store_integration_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/store ${CMAKE_CURRENT_SOURCE_DIR}/..)
