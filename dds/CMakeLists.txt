# armtrack_dds: move-only RAII owners over the Cyclone C API. The only place (with qos/) that calls
# dds_* directly.
add_library(armtrack_dds STATIC src/entity.cpp src/log.cpp)
target_include_directories(armtrack_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(armtrack_dds PUBLIC CycloneDDS::ddsc armtrack_idl)
armtrack_warnings(armtrack_dds)
