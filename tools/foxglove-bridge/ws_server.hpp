#pragma once
// A foxglove.websocket.v1 server (the protocol of github.com/foxglove/ws-protocol) on Boost.Beast,
// without Beast in this header (ws_server.cpp holds it, compiled against armtrack_net).
//
// Implemented: serverInfo, advertise on connect, subscribe / unsubscribe, messageData (binary opcode
// 1: u32 subscription id, u64 receive time ns, payload), status messages for what a client asks that
// this server does not do. The protocol has no authentication: bind to loopback unless something in
// front of it authenticates (README).
//
// publish() is called from the DDS thread and never blocks on a client: each client has a bounded
// queue of messages waiting to be sent; when it is full the oldest is dropped and counted (a slow
// client loses old samples, never delays the bus or the other clients).
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace armtrack::bridge {

struct ChannelInfo {
  std::uint32_t id = 0;
  std::string topic;            ///< e.g. patient.A/armtrack/arm_state
  std::string encoding;         ///< "json"
  std::string schema_name;      ///< e.g. armtrack::msg::ArmState
  std::string schema;           ///< the JSON Schema text
  std::string schema_encoding;  ///< "jsonschema"
};

struct ServerOptions {
  std::string address = "127.0.0.1";   ///< where to listen (loopback: the protocol has no authentication)
  std::uint16_t port = 8765;           ///< 0 = any free port
  std::size_t queue_per_client = 256;  ///< messages waiting per client; full: the oldest is dropped
  std::size_t max_clients = 64;        ///< connections beyond it are closed at once
  std::string name = "armtrack";       ///< serverInfo.name
};

struct ClientStats {
  std::string peer;
  std::size_t subscriptions = 0;
  std::uint64_t sent = 0;
  std::uint64_t dropped = 0;  ///< oldest messages dropped because the client read too slowly
};

class Server {
 public:
  /// Listens at once (throws std::runtime_error saying what could not be bound) and serves on its own
  /// thread until stop() or destruction.
  Server(ServerOptions options, std::vector<ChannelInfo> channels);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  std::uint16_t port() const;
  /// Queues `payload` for every client subscribed to `channel`; never blocks on a socket.
  void publish(std::uint32_t channel, std::uint64_t receive_ns, std::shared_ptr<const std::string> payload);
  std::vector<ClientStats> clients() const;
  /// True when some client is subscribed to `channel` (so that the caller can skip encoding).
  bool wanted(std::uint32_t channel) const;
  void stop();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace armtrack::bridge
