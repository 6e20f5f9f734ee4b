# armtrack-bench-soak: a long simulated session through the whole live system (recorder, session
# opener, fusion node, IMU and detection feeds on loop), with each node's RSS and CPU every minute,
# the database size, deadline misses and latency per 10-minute block.
add_executable(armtrack-bench-soak main.cpp)
target_link_libraries(armtrack-bench-soak PRIVATE armtrack_live SQLite::SQLite3)
add_dependencies(armtrack-bench-soak armtrack-fusion-node armtrack-live-feed armtrack-sim armtrack-recorder
                 armtrack-session)
armtrack_warnings(armtrack-bench-soak)
