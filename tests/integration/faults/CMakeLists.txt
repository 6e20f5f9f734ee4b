# Fault tests (issue 19), real processes on loopback DDS: the store's disk full, read-only and
find_package(nlohmann_json 3.11 REQUIRED)
# damaged under a live recorder; the fusion node killed and restarted, the wall clock stepped back,
# a rogue participant in a patient's partition.
armtrack_add_gtest(NAME integration_faults SOURCES store_faults_test.cpp live_faults_test.cpp
                   LIBS armtrack_live armtrack_io armtrack_store nlohmann_json::nlohmann_json TIMEOUT 240)
target_include_directories(integration_faults PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
add_dependencies(integration_faults armtrack-recorder armtrack-sessions armtrack-session armtrack-live-feed
                 armtrack-sim armtrack-fusion-node armtrack-monitor)
