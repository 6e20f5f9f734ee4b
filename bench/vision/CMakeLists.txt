add_executable(armtrack-bench-vision main.cpp accuracy.cpp node_latency.cpp end_to_end.cpp lookalike_parts.cpp)
target_link_libraries(armtrack-bench-vision PRIVATE armtrack_vision armtrack_live armtrack_io armtrack_estimator)
add_dependencies(armtrack-bench-vision armtrack-vision-node)
armtrack_warnings(armtrack-bench-vision)
