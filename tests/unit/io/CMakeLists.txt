find_package(nlohmann_json 3.11 REQUIRED)
armtrack_add_gtest(NAME io_session_folder_test SOURCES session_folder_test.cpp malformed_files_test.cpp evaluation_test.cpp
                   LIBS armtrack_io nlohmann_json::nlohmann_json)
