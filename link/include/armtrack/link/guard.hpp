#pragma once
// The hospital's front door. Cyclone 0.10.2's plain TCP listener survives a port scan, random bytes
// and a TLS ClientHello, but not a slow sender: measured here (README, "Home to hospital"), a
// connection that sends part of a message holds Cyclone's one receive thread for its read timeout
// (2 s per connection), and one that sends a byte now and then holds it for as long as it likes;
// meanwhile no home's data is read. So Cyclone listens on 127.0.0.1 only and this guard faces the
// network: it reads each connection on its own, checks that what arrives is Cyclone's TCP framing of
// DDS messages (an RTPS header, then the message-length submessage, a sane length), and hands Cyclone
// only whole messages. A connection that sends anything else, or a message too slowly, or is idle for
// long, is closed and said in the log; a home that stops reading what the hospital sends is closed
// before it can make Cyclone wait. Bounded everywhere: connections, per address, buffers.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace armtrack::link {

struct GuardOptions {
  std::string listen_host = "0.0.0.0";  ///< the address homes connect to
  std::int64_t port = 7400;             ///< the hospital's one public port
  std::int64_t backend_port = 7401;     ///< Cyclone's own listener, on 127.0.0.1
  std::int64_t max_connections = 512;   ///< open connections at most
  std::int64_t max_per_address = 32;    ///< from one address at most (a NAT hides several homes)
  double first_message_s = 5.0;         ///< a new connection must send a whole message within this
  double message_s = 10.0;              ///< a message, once begun, must be whole within this
  double idle_s = 60.0;                 ///< nothing either way this long: closed
  std::int64_t max_buffer = 4 << 20;    ///< bytes waiting towards either side at most
  std::int64_t max_message = 65536;     ///< longest DDS message accepted (Cyclone reads 64 KiB)
};

/// Counters since the start.
struct GuardStats {
  std::uint64_t accepted = 0, refused = 0, open = 0;
  std::uint64_t closed_not_dds = 0, closed_slow = 0, closed_idle = 0, closed_overflow = 0, closed_by_peer = 0;
  std::uint64_t messages = 0, bytes_in = 0, bytes_out = 0;
};

/// What the first bytes of a connection are, for the guard's decision and its log line.
struct FrameCheck {
  enum Status { kNeedMore, kComplete, kBad } status = kNeedMore;
  std::size_t length = 0;  ///< kComplete: the message's length
  std::string why;         ///< kBad: in plain words ("looks like a TLS ClientHello", ...)
};
/// Checks the start of `data` (the bytes not yet forwarded) against Cyclone's TCP framing.
FrameCheck check_frame(const std::uint8_t* data, std::size_t size, std::size_t max_message);

class Guard {
 public:
  using Log = std::function<void(const std::string&)>;
  /// Listens on listen_host:port (throws std::runtime_error when it cannot) and starts its thread.
  Guard(GuardOptions o, Log log);
  ~Guard();
  Guard(const Guard&) = delete;
  Guard& operator=(const Guard&) = delete;
  GuardStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace armtrack::link
