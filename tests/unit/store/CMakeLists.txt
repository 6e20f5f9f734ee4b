armtrack_add_gtest(NAME store_unit_tests
  SOURCES test_database.cpp test_writer.cpp test_metrics.cpp test_exports.cpp test_replication.cpp
  LIBS armtrack_store)
