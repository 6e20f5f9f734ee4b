add_executable(armtrack-bench-mcap main.cpp)
target_link_libraries(armtrack-bench-mcap PRIVATE armtrack_store armtrack_io)
armtrack_warnings(armtrack-bench-mcap)
