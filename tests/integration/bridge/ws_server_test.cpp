// The Foxglove bridge's WebSocket server without DDS: a client that stops reading loses its oldest
// messages (counted, and told so) while publish() stays quick and a reading client gets everything.
#include <gtest/gtest.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstring>
#include <thread>

#include "ws_server.hpp"

namespace armtrack::bridge {
namespace {
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = boost::asio::ip::tcp;
using Clock = std::chrono::steady_clock;

/// A foxglove.websocket.v1 client subscribed to channel 1 as subscription 7.
struct TestClient {
  boost::asio::io_context io;
  websocket::stream<tcp::socket> ws{io};
  beast::flat_buffer buf;
  explicit TestClient(std::uint16_t port) {
    boost::asio::connect(ws.next_layer(), tcp::resolver(io).resolve("127.0.0.1", std::to_string(port)));
    ws.set_option(websocket::stream_base::decorator([](websocket::request_type& r) {
      r.set(beast::http::field::sec_websocket_protocol, "foxglove.websocket.v1");
    }));
    ws.handshake("127.0.0.1", "/");
    for (const char* op : {"serverInfo", "advertise"}) EXPECT_EQ(text()["op"], op);
    ws.text(true);
    ws.write(
        boost::asio::buffer(std::string(R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":1}]})")));
  }
  nlohmann::json text() {
    ws.read(buf);
    EXPECT_TRUE(ws.got_text());
    auto j = nlohmann::json::parse(beast::buffers_to_string(buf.data()));
    buf.consume(buf.size());
    return j;
  }
};

TEST(BridgeServer, slow_client_loses_the_oldest_and_never_blocks_publish) {
  ServerOptions o;
  o.port = 0;
  o.queue_per_client = 8;
  Server server(o,
                {{1, "patient.T/armtrack/arm_state", "json", "armtrack::msg::ArmState", "{}", "jsonschema"}});
  TestClient slow(server.port()), fast(server.port());
  while (server.clients().size() < 2 || !server.wanted(1))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // both subscriptions in

  constexpr int kMessages = 200;
  std::vector<std::uint32_t> got;
  std::thread reader([&] {
    while (got.empty() || got.back() != kMessages - 1) {
      fast.ws.read(fast.buf);
      if (fast.ws.got_binary()) {
        const auto* d = static_cast<const char*>(fast.buf.data().data());
        EXPECT_EQ(d[0], 1);  // messageData
        std::uint32_t sub = 0, seq = 0;
        std::memcpy(&sub, d + 1, 4);
        std::memcpy(&seq, d + 13, 4);
        EXPECT_EQ(sub, 7u);
        got.push_back(seq);
      }
      fast.buf.consume(fast.buf.size());
    }
  });
  // 200 x 128 KB, one every 5 ms: more than the slow client's socket buffers hold.
  double slowest_ms = 0.0;
  for (std::uint32_t i = 0; i < kMessages; ++i) {
    auto payload = std::make_shared<std::string>(128 * 1024, 'x');
    std::memcpy(payload->data(), &i, 4);
    const auto t0 = Clock::now();
    server.publish(1, 1'000'000'000ull * i, payload);
    slowest_ms = std::max(slowest_ms, std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  reader.join();
  EXPECT_LT(slowest_ms, 50.0) << "publish() waited on a client";
  EXPECT_EQ(got.size(), static_cast<std::size_t>(kMessages)) << "the reading client lost messages";
  for (std::size_t i = 1; i < got.size(); ++i) ASSERT_GT(got[i], got[i - 1]) << "out of order at " << i;
  std::uint64_t dropped = 0;
  for (const auto& c : server.clients()) dropped += c.dropped;
  EXPECT_GT(dropped, 0u) << "the slow client should have lost its oldest messages";
  // The slow client, reading again, is told why it missed messages.
  bool told = false;
  for (int i = 0; i < kMessages && !told; ++i) {
    slow.ws.read(slow.buf);
    told = slow.ws.got_text() &&
           beast::buffers_to_string(slow.buf.data()).find("too slowly") != std::string::npos;
    slow.buf.consume(slow.buf.size());
  }
  EXPECT_TRUE(told);
}

TEST(BridgeServer, refuses_an_address_it_cannot_bind_in_words) {
  ServerOptions o;
  o.address = "not-an-address";
  try {
    Server s(o, {});
    FAIL() << "bound";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("expected an IP address"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace armtrack::bridge
