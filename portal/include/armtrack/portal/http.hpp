#pragma once
// The portal's own request and response: what the pure handlers take and give. The HTTP layer
// (server.cpp, the only place that knows Boost.Beast) converts to and from the wire.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace armtrack::portal {

using Headers = std::vector<std::pair<std::string, std::string>>;

/// One parsed HTTP request. Header names are lower case; values as sent.
struct Request {
  std::string method;  ///< "GET", "POST", ...
  std::string target;  ///< as sent: path and query
  Headers headers;
  std::string body;
  std::string remote_address;  ///< the peer's IP address (for the audit log and throttling)

  /// The first header of that (lower-case) name; nullptr when absent.
  const std::string* header(std::string_view name) const;
};

/// A live body: the server calls poll() when woken (wake() given to start()) and every second, and
/// writes what it returns; finished() ends the response. Implementations are thread-safe.
class EventStream {
 public:
  virtual ~EventStream() = default;
  /// Called once when the response header has been sent. `wake` may be called from any thread.
  virtual void start(std::function<void()> wake) = 0;
  /// The next bytes to send ("" = nothing now).
  virtual std::string poll() = 0;
  /// True when the stream has ended (after the last poll()).
  virtual bool finished() const = 0;
  /// The connection went away: stop waking.
  virtual void stop() = 0;
};

/// One response: a text body, a byte range of a file, or an event stream.
struct Response {
  int status = 200;
  Headers headers;
  std::string body;
  std::filesystem::path file;  ///< when set, the body is [file_offset, file_offset + file_length)
  std::uint64_t file_offset = 0;
  std::uint64_t file_length = 0;
  std::shared_ptr<EventStream> stream;  ///< when set, the body is this stream (no length)
  bool close = false;                   ///< close the connection after this response

  Response& set(std::string name, std::string value);
  const std::string* header(std::string_view name) const;
};

/// The reason phrase of a status code ("Not Found").
const char* reason(int status);

}  // namespace armtrack::portal
