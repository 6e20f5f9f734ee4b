# The link's pure parts: store-and-forward protocol (Forwarder <-> Inbox without a network), flow
# window, link state, codecs, PKI documents, the guard's framing. No DDS entities.
armtrack_add_gtest(NAME link_unit_tests
  SOURCES protocol_test.cpp guard_test.cpp rate_limit_test.cpp flow_test.cpp tcp_nodelay_test.cpp
  LIBS armtrack_link)
target_include_directories(link_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit)
