// The hospital's guard (link/guard.hpp) on loopback, in front of a stand-in for Cyclone's listener:
// Cyclone's TCP framing recognised byte by byte; garbage, a TLS ClientHello, an HTTP request and a
// slow sender closed and said in the log, while a home's whole messages reach the listener as sent.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
#include <armtrack/link/guard.hpp>

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace armtrack::link {
namespace {
using namespace std::chrono_literals;

// A DDS message as Cyclone frames it on TCP: RTPS header, the message-length submessage, a body.
std::vector<std::uint8_t> dds_message(std::size_t body) {
  std::vector<std::uint8_t> m = {'R', 'T', 'P', 'S', 2, 1, 0x01, 0x10};
  m.resize(20, 0xAB);  // the GUID prefix
  const auto len = static_cast<std::uint32_t>(28 + body);
  m.insert(m.end(), {0x81, 0x01, 4, 0, static_cast<std::uint8_t>(len), static_cast<std::uint8_t>(len >> 8),
                     static_cast<std::uint8_t>(len >> 16), static_cast<std::uint8_t>(len >> 24)});
  for (std::size_t i = 0; i < body; ++i) m.push_back(static_cast<std::uint8_t>(i));
  return m;
}

FrameCheck check(const std::vector<std::uint8_t>& m, std::size_t n = SIZE_MAX) {
  return check_frame(m.data(), std::min(n, m.size()), 65536);
}
std::vector<std::uint8_t> text(const std::string& s) { return {s.begin(), s.end()}; }

TEST(LinkGuard, recognises_cyclones_framing_and_refuses_anything_else_at_its_first_wrong_byte) {
  const auto m = dds_message(100);
  EXPECT_EQ(check(m).status, FrameCheck::kComplete);
  EXPECT_EQ(check(m).length, m.size());
  EXPECT_EQ(check(m, 27).status, FrameCheck::kNeedMore);
  EXPECT_EQ(check(m, m.size() - 1).status, FrameCheck::kNeedMore);
  EXPECT_EQ(check(text("R")).status, FrameCheck::kNeedMore);  // so far so good
  EXPECT_EQ(check(text("X")).status, FrameCheck::kBad);       // the first byte is enough
  EXPECT_EQ(check({0x16, 0x03, 0x01, 0x02, 0x00}).why, "looks like a TLS ClientHello");
  EXPECT_EQ(check(text("GET / HTTP/1.1\r\n")).why, "looks like an HTTP request");
  EXPECT_EQ(check(text("SSH-2.0-OpenSSH_9.2")).why, "looks like an SSH client");
  auto v3 = m;
  v3[4] = 3;
  EXPECT_EQ(check(v3).why, "RTPS version 3 (expected 2)");
  auto bare = m;
  bare[20] = 0x09;  // a plain RTPS submessage (INFO_TS) where Cyclone's length must be
  EXPECT_EQ(check(bare).why, "an RTPS message without Cyclone's TCP framing");
  auto huge = m;
  huge[27] = 0x7F;  // ~2 GB
  EXPECT_EQ(check(huge).status, FrameCheck::kBad);
  auto tiny = m;
  tiny[24] = 10, tiny[25] = tiny[26] = tiny[27] = 0;  // shorter than the header Cyclone subtracts
  EXPECT_EQ(check(tiny).why, "a message length of 10 bytes");
}

int listen_on(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd, 16) != 0) return -1;
  return fd;
}
int port_of(int fd) {
  sockaddr_in a{};
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  return ntohs(a.sin_port);
}
int connect_to(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 ? fd : (::close(fd), -1);
}
// True when the guard closes `fd` within `timeout` (reads until end of stream).
bool closed_within(int fd, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  char buf[256];
  while (std::chrono::steady_clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) == 1 && ::recv(fd, buf, sizeof buf, 0) <= 0) return true;
  }
  return false;
}

// Stands in for Cyclone's listener: accepts and keeps every byte it is sent.
struct Backend {
  int fd = listen_on(0);
  std::atomic<bool> stop{false};
  std::mutex m;
  std::vector<std::uint8_t> got;
  std::thread t{[this] {
    std::vector<int> conns;
    while (!stop) {
      std::vector<pollfd> ps{{fd, POLLIN, 0}};
      for (int c : conns) ps.push_back({c, POLLIN, 0});
      if (::poll(ps.data(), ps.size(), 50) <= 0) continue;
      if (ps[0].revents & POLLIN) conns.push_back(::accept(fd, nullptr, nullptr));
      for (std::size_t i = 1; i < ps.size(); ++i) {
        std::uint8_t buf[4096];
        const ssize_t n = (ps[i].revents & POLLIN) ? ::recv(ps[i].fd, buf, sizeof buf, 0) : 0;
        std::lock_guard<std::mutex> l(m);
        if (n > 0) got.insert(got.end(), buf, buf + n);
      }
    }
    for (int c : conns) ::close(c);
  }};
  ~Backend() {
    stop = true;
    t.join();
    ::close(fd);
  }
  std::size_t size() {
    std::lock_guard<std::mutex> l(m);
    return got.size();
  }
};

TEST(LinkGuard, closes_garbage_and_slow_senders_while_a_homes_messages_reach_cyclone) {
  Backend cyclone;
  ASSERT_GE(cyclone.fd, 0);
  GuardOptions o;
  o.listen_host = "127.0.0.1";
  const int probe = listen_on(0);
  o.port = port_of(probe);
  ::close(probe);
  o.backend_port = port_of(cyclone.fd);
  o.first_message_s = 0.6;
  std::mutex lm;
  std::string log;
  Guard guard(o, [&](const std::string& line) {
    std::lock_guard<std::mutex> l(lm);
    log += line + "\n";
  });

  const int home = connect_to(static_cast<int>(o.port));
  const int slow = connect_to(static_cast<int>(o.port));
  ASSERT_GE(home, 0);
  ASSERT_GE(slow, 0);
  const auto m = dds_message(300);
  ASSERT_EQ(::send(slow, m.data(), 40, 0), 40);  // begins a message and stops
  for (const auto& junk :
       {text("GET / HTTP/1.1\r\nHost: x\r\n\r\n"), std::vector<std::uint8_t>{0x16, 0x03, 0x01, 0, 0x50},
        std::vector<std::uint8_t>(64, 0x00)}) {
    const int fd = connect_to(static_cast<int>(o.port));
    ASSERT_EQ(::send(fd, junk.data(), junk.size(), 0), static_cast<ssize_t>(junk.size()));
    EXPECT_TRUE(closed_within(fd, 2000ms)) << "garbage kept open";
    ::close(fd);
  }
  // The home's messages go through whole while the slow one is still open.
  ASSERT_EQ(::send(home, m.data(), 100, 0), 100);
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(cyclone.size(), 0u) << "part of a message reached Cyclone";
  ASSERT_EQ(::send(home, m.data() + 100, m.size() - 100, 0), static_cast<ssize_t>(m.size() - 100));
  for (int i = 0; i < 100 && cyclone.size() < m.size(); ++i) std::this_thread::sleep_for(20ms);
  EXPECT_EQ(cyclone.size(), m.size());
  EXPECT_TRUE(closed_within(slow, 3000ms)) << "a slow sender kept open";
  // The guard counts a closing just after it closes: the client may see the close first.
  auto st = guard.stats();
  for (int i = 0; i < 100 && (st.closed_slow < 1 || st.closed_not_dds < 3); ++i) {
    std::this_thread::sleep_for(10ms);
    st = guard.stats();
  }
  EXPECT_EQ(st.closed_not_dds, 3u);
  EXPECT_EQ(st.closed_slow, 1u);
  EXPECT_EQ(st.messages, 1u);
  EXPECT_FALSE(closed_within(home, 200ms)) << "the home's connection was closed";
  std::lock_guard<std::mutex> l(lm);
  // One line per address per 10 s (a port scan does not flood the log); the rest are counted.
  EXPECT_NE(log.find("guard: closed the connection from 127.0.0.1:"), std::string::npos) << log;
  EXPECT_NE(log.find("looks like an HTTP request"), std::string::npos) << log;
  EXPECT_EQ(log.find("ClientHello"), std::string::npos) << log;
  ::close(home);
  ::close(slow);
}

}  // namespace
}  // namespace armtrack::link
