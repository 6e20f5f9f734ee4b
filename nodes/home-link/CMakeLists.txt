add_executable(armtrack-home-link main.cpp)
target_link_libraries(armtrack-home-link PRIVATE armtrack_link)
armtrack_warnings(armtrack-home-link)
