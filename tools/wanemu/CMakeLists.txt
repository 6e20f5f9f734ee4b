# The link's test harness (not user commands): armtrack-wanemu, the user-space WAN emulator, and
# armtrack_testbed, the network-namespace internet of the netns test and armtrack-bench-link.
find_package(nlohmann_json 3.11 REQUIRED)
add_library(armtrack_testbed STATIC emulator.cpp testbed.cpp scenario.cpp)
target_include_directories(armtrack_testbed PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(armtrack_testbed PUBLIC armtrack_live armtrack_store nlohmann_json::nlohmann_json)
armtrack_warnings(armtrack_testbed)

add_executable(armtrack-wanemu main.cpp)
target_link_libraries(armtrack-wanemu PRIVATE armtrack_testbed)
armtrack_warnings(armtrack-wanemu)
