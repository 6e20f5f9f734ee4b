// The one translation unit holding the compiled implementations of Boost.Asio (with its OpenSSL
// layer) and Boost.Beast, for BOOST_ASIO_SEPARATE_COMPILATION / BOOST_BEAST_SEPARATE_COMPILATION.
#include <boost/asio/impl/src.hpp>
#include <boost/asio/ssl/impl/src.hpp>
#include <boost/beast/src.hpp>
