# armtrack-foxglove-bridge: the live bus as a Foxglove WebSocket endpoint (Boost.Beast through
# armtrack_net; JSON through nlohmann-json).
find_package(nlohmann_json 3.11 REQUIRED)
add_executable(armtrack-foxglove-bridge main.cpp messages.cpp ws_server.cpp)
target_link_libraries(armtrack-foxglove-bridge PRIVATE armtrack_live armtrack_net nlohmann_json::nlohmann_json)
armtrack_warnings(armtrack-foxglove-bridge)
