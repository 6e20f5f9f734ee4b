# The home-to-hospital link as users run it: armtrack home and armtrack hospital with DDS Security,
# on loopback (always), and in a small internet of network namespaces with NAT and an emulated WAN
# (skipped, with the reason, where namespaces cannot be made).
find_package(nlohmann_json 3.11 REQUIRED)
armtrack_add_gtest(NAME integration_link
  SOURCES loopback_test.cpp netns_test.cpp link_fixture.cpp
  LIBS armtrack_link armtrack_testbed nlohmann_json::nlohmann_json
  TIMEOUT 900)
target_include_directories(integration_link PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/.. ${PROJECT_SOURCE_DIR}/tests/unit)
add_dependencies(integration_link armtrack-home armtrack-hospital armtrack-home-link armtrack-pki armtrack-wanemu
                 armtrack-sessions armtrack-monitor armtrack-recorder armtrack-fusion-node armtrack-live-feed
                 armtrack-sim)
