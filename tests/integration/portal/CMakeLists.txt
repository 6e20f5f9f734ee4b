# The portal against both index databases (SQLite, and PostgreSQL on a server each test process
# starts itself), through its sockets (TLS versions, limits), and as a user runs the command.
find_package(PkgConfig REQUIRED)
find_package(OpenSSL 3 REQUIRED)
pkg_check_modules(PORTAL_PQXX REQUIRED IMPORTED_TARGET libpqxx)
armtrack_add_gtest(NAME portal_integration_tests
  SOURCES index_test.cpp matrix_test.cpp server_test.cpp cli_test.cpp
  LIBS armtrack_portal PkgConfig::PORTAL_PQXX SQLite::SQLite3 OpenSSL::SSL OpenSSL::Crypto
  TIMEOUT 180)
target_include_directories(portal_integration_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration
  ${PROJECT_SOURCE_DIR}/tests/unit/portal ${PROJECT_SOURCE_DIR}/tests/unit/store)
target_compile_options(portal_integration_tests PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

# Test data for the browser tests and the benchmark: stores, big indexes, a DDS publisher of arm
# states with known values.
add_executable(armtrack-portal-fixture fixture.cpp)
target_link_libraries(armtrack-portal-fixture PRIVATE armtrack_portal armtrack_live)
target_include_directories(armtrack-portal-fixture PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/store)
armtrack_warnings(armtrack-portal-fixture)
target_compile_options(armtrack-portal-fixture PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
