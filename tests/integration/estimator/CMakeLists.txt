armtrack_add_gtest(NAME estimator_integration_tests SOURCES fuse_cli_test.cpp LIBS armtrack_io TIMEOUT 120)
target_include_directories(estimator_integration_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/.. ${PROJECT_SOURCE_DIR}/tests/unit/io)
