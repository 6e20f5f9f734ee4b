armtrack_add_gtest(NAME imu_integration_tests SOURCES orient_cli_test.cpp LIBS armtrack_io TIMEOUT 120)
target_include_directories(imu_integration_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/.. ${PROJECT_SOURCE_DIR}/tests/unit/io)
