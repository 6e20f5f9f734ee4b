if(TARGET armtrack_bridge)
  armtrack_add_gtest(NAME bridge_server_tests SOURCES ws_server_test.cpp LIBS armtrack_bridge TIMEOUT 120)
endif()
