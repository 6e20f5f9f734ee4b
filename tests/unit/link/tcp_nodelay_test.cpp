// set_tcp_nodelay_on_port: Nagle's algorithm turned off on this process's TCP sockets of one port, and
// on no other, on plain loopback sockets (what it does to Cyclone's is measured by armtrack-bench-link).
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <armtrack/link/tcp_nodelay.hpp>

namespace armtrack::link {
namespace {

struct Fd {
  int fd = -1;
  explicit Fd(int f) : fd(f) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

// A listener on an ephemeral loopback port; returns its port.
int listen_on_loopback(const Fd& s) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  if (::bind(s.fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(s.fd, 4) != 0 ||
      ::getsockname(s.fd, reinterpret_cast<sockaddr*>(&a), &len) != 0)
    return -1;
  return ntohs(a.sin_port);
}

int connect_to(const Fd& s, int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  return ::connect(s.fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
}

int nodelay(int fd) {
  int on = -1;
  socklen_t len = sizeof on;
  return ::getsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &on, &len) == 0 ? on : -1;
}

TEST(TcpNodelay, is_set_on_both_ends_of_the_port_and_nowhere_else) {
  Fd listener(::socket(AF_INET, SOCK_STREAM, 0)), other_listener(::socket(AF_INET, SOCK_STREAM, 0));
  const int port = listen_on_loopback(listener), other = listen_on_loopback(other_listener);
  ASSERT_GT(port, 0);
  ASSERT_GT(other, 0);
  Fd client(::socket(AF_INET, SOCK_STREAM, 0)), other_client(::socket(AF_INET, SOCK_STREAM, 0));
  ASSERT_EQ(connect_to(client, port), 0);
  ASSERT_EQ(connect_to(other_client, other), 0);
  Fd accepted(::accept(listener.fd, nullptr, nullptr)),
      other_accepted(::accept(other_listener.fd, nullptr, nullptr));
  ASSERT_GE(accepted.fd, 0);
  ASSERT_GE(other_accepted.fd, 0);
  Fd udp(::socket(AF_INET, SOCK_DGRAM, 0));
  ASSERT_EQ(nodelay(client.fd), 0) << "a new TCP socket has Nagle on";

  // The client (peer port), the accepted socket and the listener (local port).
  EXPECT_EQ(set_tcp_nodelay_on_port(port), 3u);
  EXPECT_EQ(nodelay(client.fd), 1);
  EXPECT_EQ(nodelay(accepted.fd), 1);
  EXPECT_EQ(nodelay(other_client.fd), 0) << "a socket of another port is left alone";
  EXPECT_EQ(nodelay(other_accepted.fd), 0);
  EXPECT_EQ(set_tcp_nodelay_on_port(port), 0u) << "nothing left to set the second time";
}

TEST(TcpNodelay, a_port_nobody_uses_sets_nothing) { EXPECT_EQ(set_tcp_nodelay_on_port(1), 0u); }

}  // namespace
}  // namespace armtrack::link
