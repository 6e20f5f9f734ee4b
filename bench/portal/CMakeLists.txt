find_package(OpenSSL 3 REQUIRED)
add_executable(armtrack-bench-portal main.cpp)
# The raw HTTPS client of the portal's tests (OpenSSL directly), for requests no browser would send.
target_include_directories(armtrack-bench-portal PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration/portal)
target_link_libraries(armtrack-bench-portal PRIVATE armtrack_portal armtrack_live OpenSSL::SSL OpenSSL::Crypto)
armtrack_warnings(armtrack-bench-portal)
target_compile_definitions(armtrack-bench-portal PRIVATE ARMTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(armtrack-bench-portal PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
add_dependencies(armtrack-bench-portal armtrack-portal armtrack-portal-fixture)
