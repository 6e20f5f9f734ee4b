// The portal's HTTPS layer through real sockets on loopback: TLS versions, its own limits.
#include <armtrack/portal/server.hpp>
#include <armtrack/portal/tls.hpp>

#include <thread>

#include "app_fixture.hpp"
#include "common/process.hpp"
#include "https_client.hpp"

namespace armtrack::portal::testing {
namespace {

using namespace std::chrono_literals;

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    make_self_signed(f.dir() / "cert.pem", f.dir() / "key.pem");
    ServerOptions o;
    o.port = 0;
    o.certificate = f.dir() / "cert.pem";
    o.private_key = f.dir() / "key.pem";
    server = std::make_unique<Server>(f.app(), o);
    server->start();
    port = server->port();
  }
  void TearDown() override { server.reset(); }
  std::string s_client(const std::string& flags) {
    return armtrack::testing::run_command("echo | timeout 20 openssl s_client -connect 127.0.0.1:" +
                                              std::to_string(port) + " " + flags + " 2>&1",
                                          &rc);
  }
  AppFixture f;
  std::unique_ptr<Server> server;
  int port = 0;
  int rc = 0;
};

TEST_F(ServerTest, speaks_tls_1_2_and_1_3_and_refuses_1_1) {
  auto out = s_client("-tls1_3");
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("TLSv1.3"), std::string::npos) << out;
  out = s_client("-tls1_2");
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("TLSv1.2"), std::string::npos) << out;
  // The client is allowed TLS 1.1 (security level 0), so that the refusal is the server's.
  out = s_client("-tls1_1 -cipher DEFAULT@SECLEVEL=0");
  EXPECT_NE(rc, 0) << out;
  EXPECT_NE(out.find("alert protocol version"), std::string::npos) << out;  // the server's refusal
  EXPECT_NE(out.find("Cipher is (NONE)"), std::string::npos) << out;
}

TEST_F(ServerTest, answers_over_https_with_hsts) {
  TlsConnection c(port);
  c.write("GET /login HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  const auto r = c.read();
  EXPECT_EQ(status_of(r), 200) << r.substr(0, 200);
  EXPECT_NE(r.find("Strict-Transport-Security: max-age=31536000"), std::string::npos);
  EXPECT_EQ(r.find("Server:"), std::string::npos);
  c.write("HEAD /login HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");  // the same connection, kept alive
  EXPECT_EQ(status_of(c.read(2s)), 200);
}

TEST_F(ServerTest, a_9_kib_header_gets_431) {
  TlsConnection c(port);
  c.write("GET /login HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Pad: " + std::string(9 * 1024, 'a') + "\r\n\r\n");
  const auto r = c.read();
  EXPECT_EQ(status_of(r), 431) << r.substr(0, 200);
  EXPECT_EQ(server->stats().header_too_large.load(), 1u);
}

TEST_F(ServerTest, a_2_mib_body_gets_413) {
  TlsConnection c(port);
  const std::size_t size = 2 * 1024 * 1024;
  c.write(
      "POST /login HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/x-www-form-urlencoded\r\n"
      "Content-Length: " +
      std::to_string(size) + "\r\n\r\n");
  c.write(std::string(64 * 1024, 'a'));  // the first part of it
  const auto r = c.read();
  EXPECT_EQ(status_of(r), 413) << r.substr(0, 200);
}

TEST_F(ServerTest, a_client_sending_one_byte_every_5_s_is_dropped_within_10_s) {
  // Two at once: one trickling its TLS handshake, one trickling a request after it.
  std::chrono::milliseconds handshake{-1}, request{-1};
  std::thread raw([&] {
    TlsConnection c(port, false);
    const std::string hello = "\x16\x03\x01\x00\xf0\x01\x00\x00\xec\x03\x03";
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < hello.size() && std::chrono::steady_clock::now() - t0 < 15s; ++i) {
      if (!c.write(hello.substr(i, 1))) break;
      const auto closed = c.wait_closed(5s);
      if (closed.count() >= 0) break;
    }
    if (c.closed())
      handshake =
          std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0);
  });
  TlsConnection c(port);
  const std::string req = "GET /login HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < req.size() && std::chrono::steady_clock::now() - t0 < 15s; ++i) {
    if (!c.write(req.substr(i, 1))) break;
    if (c.wait_closed(5s).count() >= 0) break;
  }
  if (c.closed())
    request = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0);
  raw.join();
  EXPECT_GT(request.count(), 0) << "never dropped";
  EXPECT_LE(request.count(), 10000);
  EXPECT_GT(handshake.count(), 0) << "never dropped";
  EXPECT_LE(handshake.count(), 10000);
}

}  // namespace
}  // namespace armtrack::portal::testing
