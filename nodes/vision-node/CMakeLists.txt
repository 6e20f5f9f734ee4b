add_executable(armtrack-vision-node main.cpp convert.cpp)
target_link_libraries(armtrack-vision-node PRIVATE armtrack_vision armtrack_live opencv_highgui)
armtrack_warnings(armtrack-vision-node)
