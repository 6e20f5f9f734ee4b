# armtrack-foxglove-bridge: the live bus as a Foxglove WebSocket endpoint (Boost.Beast through
# armtrack_net; JSON through nlohmann-json). armtrack_bridge: the server and the JSON encoding, which
# tests drive without DDS.
find_package(nlohmann_json 3.11 REQUIRED)
add_library(armtrack_bridge STATIC ws_server.cpp messages.cpp)
target_include_directories(armtrack_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(armtrack_bridge PUBLIC armtrack_dds armtrack_net nlohmann_json::nlohmann_json)
armtrack_warnings(armtrack_bridge)
add_executable(armtrack-foxglove-bridge main.cpp)
target_link_libraries(armtrack-foxglove-bridge PRIVATE armtrack_bridge armtrack_live)
armtrack_warnings(armtrack-foxglove-bridge)
