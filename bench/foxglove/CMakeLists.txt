# armtrack-bench-foxglove: the bridge's added latency and CPU with Beast WebSocket clients.
find_package(nlohmann_json 3.11 REQUIRED)
add_executable(armtrack-bench-foxglove main.cpp)
target_link_libraries(armtrack-bench-foxglove PRIVATE armtrack_live armtrack_net nlohmann_json::nlohmann_json)
add_dependencies(armtrack-bench-foxglove armtrack-foxglove-bridge)
armtrack_warnings(armtrack-bench-foxglove)
