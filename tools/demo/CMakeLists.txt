# armtrack-demo: the README's main job. armtrack-live-feed: real-time replay of a session folder onto
# the bus (the demo's simulated IMU, its fallback detections without a vision node, the live tests,
# the live benchmark).
add_executable(armtrack-live-feed feed.cpp clock.cpp)
target_link_libraries(armtrack-live-feed PRIVATE armtrack_live armtrack_io armtrack_vision)
armtrack_warnings(armtrack-live-feed)

add_executable(armtrack-demo main.cpp nodes.cpp watch.cpp report.cpp clock.cpp)
find_package(nlohmann_json 3.11 REQUIRED)
target_link_libraries(armtrack-demo PRIVATE armtrack_live armtrack_io armtrack_store armtrack_vision
                                            nlohmann_json::nlohmann_json)
target_compile_definitions(armtrack-demo PRIVATE ARMTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The nodes and tools it starts (all must be built for the full demo; it says what it falls back to).
add_dependencies(armtrack-demo armtrack-live-feed armtrack-fusion-node armtrack-sim armtrack-render
                 armtrack-vision-node armtrack-recorder armtrack-imu-node armtrack-sessions)
armtrack_warnings(armtrack-demo)
