# armtrack-bench-link: the home-to-hospital link's figures over the user-space emulated WAN in
# network namespaces (tools/wanemu): live delay with and without DDS Security, bandwidth per patient
# live and during catch-up, catch-up after an outage, a long session's backfill, the hospital's CPU;
# --homes 20 --home-namespaces 4: 20 homes into one hospital (fleet.cpp).
add_executable(armtrack-bench-link main.cpp fleet.cpp)
target_link_libraries(armtrack-bench-link PRIVATE armtrack_testbed armtrack_live)
add_dependencies(armtrack-bench-link armtrack-home armtrack-hospital armtrack-home-link armtrack-pki
                 armtrack-wanemu armtrack-sim armtrack-sessions armtrack-recorder armtrack-fusion-node
                 armtrack-live-feed)
armtrack_warnings(armtrack-bench-link)
