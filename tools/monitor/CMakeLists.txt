add_executable(armtrack-monitor main.cpp bus_view.cpp)
find_package(nlohmann_json 3.11 REQUIRED)
target_link_libraries(armtrack-monitor PRIVATE armtrack_live nlohmann_json::nlohmann_json)
armtrack_warnings(armtrack-monitor)
