# armtrack_qos: one named QoS profile per kind of stream. Nodes never call dds_qset_* themselves.
add_library(armtrack_qos STATIC src/profiles.cpp src/link_profiles.cpp)
target_include_directories(armtrack_qos PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(armtrack_qos PUBLIC armtrack_dds)
armtrack_warnings(armtrack_qos)
