find_package(nlohmann_json 3.11 REQUIRED)
armtrack_add_gtest(NAME store_unit_tests
  SOURCES test_database.cpp test_writer.cpp test_metrics.cpp test_exports.cpp test_mcap.cpp test_replication.cpp
  LIBS armtrack_store nlohmann_json::nlohmann_json)
