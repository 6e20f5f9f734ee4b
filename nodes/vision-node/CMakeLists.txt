add_executable(armtrack-vision-node main.cpp convert.cpp fusion_link.cpp preview.cpp)
target_link_libraries(armtrack-vision-node PRIVATE armtrack_vision armtrack_live armtrack_io opencv_highgui)
armtrack_warnings(armtrack-vision-node)
