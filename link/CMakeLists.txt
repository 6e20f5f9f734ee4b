# armtrack_link: the home-to-hospital link (issue #14): the WAN domain's configuration (TCP + DDS
# Security), the PKI, store-and-forward over DDS (store/replication.hpp underneath), flow control,
# the watchdog, the link's state, the hospital's TCP guard. The thin commands are armtrack home,
# armtrack hospital, armtrack pki and the home's link process (nodes/home-link).
file(GLOB LINK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(armtrack_link STATIC ${LINK_SOURCES})
target_include_directories(armtrack_link PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(OpenSSL REQUIRED)
find_library(ZSTD_LIBRARY zstd REQUIRED)
target_link_libraries(armtrack_link PUBLIC armtrack_live armtrack_store armtrack_qos
                      PRIVATE OpenSSL::Crypto ${ZSTD_LIBRARY})
armtrack_warnings(armtrack_link)
