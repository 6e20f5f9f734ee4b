# portal/ without sockets or DDS: parsers, passwords, throttling, alerts, the live hub and its event
# stream, and the request handling (App) over a SQLite index in a temporary folder.
armtrack_add_gtest(NAME unit_portal
  SOURCES parse_test.cpp password_test.cpp throttle_test.cpp alerts_test.cpp live_test.cpp app_test.cpp
  LIBS armtrack_portal SQLite::SQLite3
  TIMEOUT 120)
target_include_directories(unit_portal PRIVATE ${PROJECT_SOURCE_DIR}/portal/src ${PROJECT_SOURCE_DIR}/tests/unit/store)
# GCC 12 reports false -Wrestrict overlaps in std::string operator+ chains at -O3 (GCC bug 105651);
# the tests build strings that way, the library avoids it.
target_compile_options(unit_portal PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
