# armtrack_store: the SQLite session store, exports (folder, csv, trc, mot, c3d, mcap), clinical metrics
# and the HTML report (JSON through nlohmann-json). No DDS here: the recorder node and playback tool
# convert DDS samples to the plain records of records.hpp.
find_package(nlohmann_json 3.11 REQUIRED)
find_package(zstd REQUIRED)  # MCAP chunks (Debian's libzstd-dev)
find_package(ZLIB REQUIRED)  # MCAP CRC32s
find_library(ARMTRACK_LZ4_LIBRARY lz4 REQUIRED)  # reading lz4 MCAP chunks of other writers

# The MCAP export's schema is the text of idl/armtrack.idl (omgidl): generated into the build tree,
# again whenever the IDL changes.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/idl/armtrack.idl)
file(READ ${PROJECT_SOURCE_DIR}/idl/armtrack.idl ARMTRACK_IDL_TEXT)
set(idl_cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/armtrack_idl_text.cpp)
file(WRITE ${idl_cpp}.tmp
     "// Generated from idl/armtrack.idl by store/CMakeLists.txt.\n"
     "namespace armtrack::store::detail {\nextern const char* const kArmtrackIdl;\n"
     "const char* const kArmtrackIdl = R\"armtrack_idl(${ARMTRACK_IDL_TEXT})armtrack_idl\";\n}\n")
configure_file(${idl_cpp}.tmp ${idl_cpp} COPYONLY)

file(GLOB STORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(armtrack_store STATIC ${STORE_SOURCES} ${idl_cpp})
target_include_directories(armtrack_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(armtrack_store PUBLIC armtrack_io armtrack_estimator SQLite::SQLite3 Threads::Threads
                                     PRIVATE nlohmann_json::nlohmann_json zstd::libzstd_shared ZLIB::ZLIB
                                             ${ARMTRACK_LZ4_LIBRARY})
armtrack_warnings(armtrack_store)
