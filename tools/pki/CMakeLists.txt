add_executable(armtrack-pki main.cpp)
target_link_libraries(armtrack-pki PRIVATE armtrack_link)
armtrack_warnings(armtrack-pki)
