# armtrack_store: the SQLite session store, exports (folder, csv, trc, mot, c3d), clinical metrics and
# the HTML report (JSON through nlohmann-json). No DDS here: the recorder node and playback tool convert DDS samples to the plain
# records of records.hpp.
file(GLOB STORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(armtrack_store STATIC ${STORE_SOURCES})
target_include_directories(armtrack_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(nlohmann_json 3.11 REQUIRED)
target_link_libraries(armtrack_store PUBLIC armtrack_io armtrack_estimator SQLite::SQLite3 Threads::Threads
                                     PRIVATE nlohmann_json::nlohmann_json)
armtrack_warnings(armtrack_store)
