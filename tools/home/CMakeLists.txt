# armtrack home: a patient's home (its nodes, recorder and the link to the hospital) as processes.
add_executable(armtrack-home main.cpp supervisor.cpp)
target_link_libraries(armtrack-home PRIVATE armtrack_link)
add_dependencies(armtrack-home armtrack-home-link armtrack-recorder armtrack-fusion-node armtrack-live-feed
                 armtrack-sim armtrack-session)
armtrack_warnings(armtrack-home)
