#pragma once
// The HTTPS layer: Boost.Beast over Asio and OpenSSL (server.cpp is the only file of the portal
// that includes Beast). It owns the sockets, TLS (1.2 and 1.3 only, forward-secret AEAD ciphers),
// its own limits (header size, body size, time to send a request), and hands each parsed request to
// App::handle() on a worker thread, so that a slow page never holds up the live streams.
#include <armtrack/portal/app.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

namespace armtrack::portal {

struct ServerOptions {
  std::string address = "127.0.0.1";        ///< IP address to listen on
  std::uint16_t port = 8443;                ///< 0 = any free port (see Server::port())
  std::filesystem::path certificate;        ///< PEM certificate chain
  std::filesystem::path private_key;        ///< PEM private key
  std::size_t header_limit = 8 * 1024;      ///< request header bytes; more answers 431
  std::size_t body_limit = 1024 * 1024;     ///< request body bytes; more answers 413
  std::chrono::seconds request_timeout{7};  ///< TLS handshake, or a whole request, or an idle
                                            ///< keep-alive connection: closed after this long
  std::chrono::seconds write_timeout{60};   ///< a response the client does not read
  int io_threads = 2;                       ///< threads running the sockets
  int workers = 4;                          ///< threads running App::handle()
  int max_connections = 1000;               ///< more are closed at once
};

/// Counters for the benchmark and the log.
struct ServerStats {
  std::atomic<std::uint64_t> connections{0}, requests{0}, header_too_large{0}, body_too_large{0}, timeouts{0},
      tls_failures{0}, streams_open{0};
};

class Server {
 public:
  /// Loads the certificate and key and binds the address. Throws std::runtime_error in plain
  /// words (no such file, key does not match, address in use).
  Server(App& app, const ServerOptions& options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// The port actually bound.
  std::uint16_t port() const;
  /// Serves until stop() (blocks; runs io_threads threads including the caller's).
  void run();
  /// Serves on background threads; returns at once.
  void start();
  /// Stops serving (from any thread, or a signal watcher); run() returns.
  void stop();
  const ServerStats& stats() const;

  struct Impl;  ///< server.cpp's (public only so that its connections can name it)

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace armtrack::portal
