armtrack_add_gtest(NAME imu_unit_test
  SOURCES dbc_test.cpp assembler_test.cpp candump_test.cpp clock_test.cpp orientation_test.cpp raw_table_test.cpp
  LIBS armtrack_imu)
target_include_directories(imu_unit_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/io)
