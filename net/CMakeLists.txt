# armtrack_net: Boost.Beast and Boost.Asio (with OpenSSL) compiled once, for every HTTP/WebSocket
# server in the project (the portal, the Foxglove bridge). Beast is header-only and one translation
# unit that includes it takes ~30 s to compile (shared FACTS.md); with separate compilation its
# implementation is built here, once, and users include only the declarations they need.
find_package(Boost 1.81 EXACT REQUIRED)
find_package(OpenSSL 3 REQUIRED)
add_library(armtrack_net STATIC src/beast.cpp)
target_compile_definitions(armtrack_net PUBLIC BOOST_BEAST_SEPARATE_COMPILATION BOOST_ASIO_SEPARATE_COMPILATION
                                               BOOST_ASIO_NO_DEPRECATED)
target_include_directories(armtrack_net SYSTEM PUBLIC ${Boost_INCLUDE_DIRS})
target_link_libraries(armtrack_net PUBLIC OpenSSL::SSL OpenSSL::Crypto Threads::Threads)
# Boost's own sources are not held to the project's warning flags.
armtrack_warnings(armtrack_net)
