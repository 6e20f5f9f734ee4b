add_executable(armtrack-bench-imu main.cpp orientation_bench.cpp decode_bench.cpp node_cpu.cpp)
target_link_libraries(armtrack-bench-imu PRIVATE armtrack_imu armtrack_live armtrack_estimator)
add_dependencies(armtrack-bench-imu armtrack-imu-node armtrack-sim armtrack-can)
armtrack_warnings(armtrack-bench-imu)
