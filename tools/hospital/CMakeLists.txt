find_package(nlohmann_json REQUIRED)
add_executable(armtrack-hospital main.cpp status.cpp bind_loopback.cpp)
target_link_libraries(armtrack-hospital PRIVATE armtrack_link nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
armtrack_warnings(armtrack-hospital)
