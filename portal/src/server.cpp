// The portal's HTTPS server on Boost.Beast (the only portal file that includes it; Beast's and
// Asio's implementations are compiled once in armtrack_net). One Connection per socket, on its own
// strand: TLS handshake, read a request under the portal's limits, run App::handle() on a worker
// thread, write the response (text, a byte range of a file, or an event stream), repeat.
#include <openssl/ssl.h>
#include <armtrack/portal/parse.hpp>
#include <armtrack/portal/server.hpp>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <cstdio>
#include <fstream>
#include <thread>

namespace armtrack::portal {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
namespace ssl = net::ssl;
using tcp = net::ip::tcp;
using error_code = beast::error_code;

struct Server::Impl {
  App& app;
  ServerOptions options;
  net::io_context ioc;
  ssl::context tls{ssl::context::tls_server};
  tcp::acceptor acceptor{ioc};
  net::thread_pool workers;
  std::vector<std::thread> threads;
  ServerStats stats;
  std::atomic<int> open{0};

  Impl(App& a, const ServerOptions& o)
      : app(a), options(o), workers(static_cast<std::size_t>(std::max(1, o.workers))) {}
  void accept();
};

namespace {

class Connection : public std::enable_shared_from_this<Connection> {
 public:
  Connection(tcp::socket&& socket, Server::Impl& s)
      : s_(s), stream_(std::move(socket), s.tls), timer_(stream_.get_executor()) {
    error_code ec;
    const auto ep = beast::get_lowest_layer(stream_).socket().remote_endpoint(ec);
    remote_ = ec ? "" : ep.address().to_string();
    ++s_.open;
    ++s_.stats.connections;
  }
  ~Connection() {
    if (stream_open_) --s_.stats.streams_open;
    if (live_) live_->stop();
    --s_.open;
  }

  void start() {
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] {
      beast::get_lowest_layer(self->stream_).expires_after(self->s_.options.request_timeout);
      self->stream_.async_handshake(ssl::stream_base::server, [self](error_code ec) {
        if (ec) {
          ++self->s_.stats.tls_failures;
          return;
        }
        self->read();
      });
    });
  }

 private:
  void read() {
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(s_.options.header_limit));
    parser_->body_limit(s_.options.body_limit);
    // One deadline for the whole request (or an idle keep-alive wait): a client that trickles bytes
    // is dropped when it passes, however often it sends one.
    beast::get_lowest_layer(stream_).expires_after(s_.options.request_timeout);
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(error_code ec) {
    if (ec == http::error::header_limit) {
      ++s_.stats.header_too_large;
      return fail(
          431, "The request's header is larger than " + std::to_string(s_.options.header_limit) + " bytes.");
    }
    if (ec == http::error::body_limit) {
      ++s_.stats.body_too_large;
      return fail(413,
                  "The request's body is larger than " + std::to_string(s_.options.body_limit) + " bytes.");
    }
    if (ec == beast::error::timeout) {
      ++s_.stats.timeouts;
      return close();
    }
    if (ec == http::error::end_of_stream || ec == net::error::eof || ec == ssl::error::stream_truncated)
      return close();
    if (ec)
      return ec.category() == http::make_error_code(http::error::bad_target).category()
                 ? fail(400, "The request is not valid HTTP.")
                 : close();
    ++s_.stats.requests;
    auto msg = parser_->release();
    Request req;
    req.method = std::string(msg.method_string());
    req.target = std::string(msg.target());
    for (const auto& f : msg) {
      std::string name(f.name_string());
      for (auto& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      req.headers.emplace_back(std::move(name), std::string(f.value()));
    }
    req.body = std::move(msg.body());
    req.remote_address = remote_;
    keep_alive_ = msg.keep_alive();
    head_ = msg.method() == http::verb::head;
    beast::get_lowest_layer(stream_).expires_never();
    net::post(s_.workers, [self = shared_from_this(), req = std::move(req)] {
      auto res = std::make_shared<Response>(self->s_.app.handle(req));
      net::post(self->stream_.get_executor(), [self, res] { self->respond(std::move(*res)); });
    });
  }

  void fail(int status, const std::string& text) {
    Response r;
    r.status = status;
    r.body = text + "\n";
    r.set("Content-Type", "text/plain; charset=utf-8");
    r.close = true;
    keep_alive_ = false;
    respond(std::move(r));
  }

  void respond(Response r) {
    res_ = std::move(r);
    head_msg_ = {};
    head_msg_.result(static_cast<unsigned>(res_.status));
    head_msg_.version(11);
    for (const auto& [k, v] : res_.headers)
      if (safe_header_value(k) && safe_header_value(v)) head_msg_.insert(k, v);
    if (res_.stream) {
      keep_alive_ = false;  // the body ends when the connection does
    } else {
      head_msg_.content_length(res_.file.empty() ? res_.body.size() : res_.file_length);
    }
    head_msg_.keep_alive(keep_alive_ && !res_.close);
    serializer_.emplace(head_msg_);
    beast::get_lowest_layer(stream_).expires_after(s_.options.write_timeout);
    http::async_write_header(stream_, *serializer_, [self = shared_from_this()](error_code ec, std::size_t) {
      if (ec) return self->close();
      self->write_body();
    });
  }

  void write_body() {
    if (res_.stream && !head_) return start_stream();
    if (head_ || (res_.file.empty() && res_.body.empty())) return done();
    if (res_.file.empty()) {
      net::async_write(stream_, net::buffer(res_.body),
                       [self = shared_from_this()](error_code ec, std::size_t) {
                         if (ec) return self->close();
                         self->done();
                       });
      return;
    }
    file_.open(res_.file, std::ios::binary);
    file_.seekg(static_cast<std::streamoff>(res_.file_offset));
    remaining_ = res_.file_length;
    write_file_chunk();
  }

  void write_file_chunk() {
    if (remaining_ == 0) return done();
    chunk_.resize(static_cast<std::size_t>(std::min<std::uint64_t>(remaining_, 64 * 1024)));
    file_.read(chunk_.data(), static_cast<std::streamsize>(chunk_.size()));
    if (file_.gcount() != static_cast<std::streamsize>(chunk_.size())) return close();  // the file shrank
    remaining_ -= chunk_.size();
    beast::get_lowest_layer(stream_).expires_after(s_.options.write_timeout);
    net::async_write(stream_, net::buffer(chunk_), [self = shared_from_this()](error_code ec, std::size_t) {
      if (ec) return self->close();
      self->write_file_chunk();
    });
  }

  void done() {
    file_.close();
    if (!keep_alive_ || res_.close) return close();
    read();
  }

  // Event stream: write whenever the stream has something (woken by the hub) and at least once a
  // second (its status; a write to a client that left fails and ends the connection).
  void start_stream() {
    live_ = res_.stream;
    stream_open_ = true;
    ++s_.stats.streams_open;
    std::weak_ptr<Connection> weak = shared_from_this();
    live_->start([weak] {
      if (auto self = weak.lock()) net::post(self->stream_.get_executor(), [self] { self->pump(); });
    });
    tick();
    pump();
  }

  void tick() {
    timer_.expires_after(std::chrono::seconds(1));
    timer_.async_wait([self = shared_from_this()](error_code ec) {
      if (ec || self->closed_) return;
      self->pump();
      self->tick();
    });
  }

  void pump() {
    if (closed_) return;
    if (writing_) {
      dirty_ = true;
      return;
    }
    out_ = live_->poll();
    if (out_.empty()) {
      if (live_->finished()) close();
      return;
    }
    writing_ = true;
    beast::get_lowest_layer(stream_).expires_after(std::chrono::seconds(10));
    net::async_write(stream_, net::buffer(out_), [self = shared_from_this()](error_code ec, std::size_t) {
      self->writing_ = false;
      if (ec) return self->close();
      if (self->live_->finished()) return self->close();
      if (self->dirty_) {
        self->dirty_ = false;
        self->pump();
      }
    });
  }

  void close() {
    if (closed_) return;
    closed_ = true;
    timer_.cancel();
    if (live_) live_->stop();
    beast::get_lowest_layer(stream_).expires_after(std::chrono::seconds(2));
    stream_.async_shutdown([self = shared_from_this()](error_code) {
      error_code ignored;
      beast::get_lowest_layer(self->stream_).socket().shutdown(tcp::socket::shutdown_both, ignored);
      beast::get_lowest_layer(self->stream_).close();
    });
  }

  Server::Impl& s_;
  beast::ssl_stream<beast::tcp_stream> stream_;
  net::steady_timer timer_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::string remote_;
  bool keep_alive_ = true, head_ = false, closed_ = false, writing_ = false, dirty_ = false,
       stream_open_ = false;
  Response res_;
  http::response<http::empty_body> head_msg_;
  std::optional<http::response_serializer<http::empty_body>> serializer_;
  std::ifstream file_;
  std::uint64_t remaining_ = 0;
  std::vector<char> chunk_;
  std::shared_ptr<EventStream> live_;
  std::string out_;
};

void configure_tls(ssl::context& tls, const ServerOptions& o) {
  tls.set_options(ssl::context::default_workarounds | ssl::context::no_sslv2 | ssl::context::no_sslv3 |
                  ssl::context::no_tlsv1 | ssl::context::no_tlsv1_1 | ssl::context::single_dh_use |
                  ssl::context::no_compression);
  SSL_CTX_set_min_proto_version(tls.native_handle(), TLS1_2_VERSION);
  // TLS 1.2: forward-secret AEAD suites only (TLS 1.3's are all such).
  SSL_CTX_set_cipher_list(tls.native_handle(), "ECDHE+AESGCM:ECDHE+CHACHA20");
  SSL_CTX_set_options(tls.native_handle(), SSL_OP_NO_RENEGOTIATION | SSL_OP_CIPHER_SERVER_PREFERENCE);
  error_code ec;
  tls.use_certificate_chain_file(o.certificate.string(), ec);
  if (ec)
    throw std::runtime_error("cannot use the certificate " + o.certificate.string() + ": " + ec.message());
  tls.use_private_key_file(o.private_key.string(), ssl::context::pem, ec);
  if (ec)
    throw std::runtime_error("cannot use the private key " + o.private_key.string() + ": " + ec.message());
  if (SSL_CTX_check_private_key(tls.native_handle()) != 1)
    throw std::runtime_error("the private key " + o.private_key.string() +
                             " does not belong to the certificate " + o.certificate.string());
}

}  // namespace

void Server::Impl::accept() {
  acceptor.async_accept(net::make_strand(ioc), [this](error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted) return;
    if (!ec) {
      if (open.load() >= options.max_connections) {
        error_code ignored;
        socket.close(ignored);
      } else {
        std::make_shared<Connection>(std::move(socket), *this)->start();
      }
    }
    accept();
  });
}

Server::Server(App& app, const ServerOptions& options) : impl_(std::make_unique<Impl>(app, options)) {
  configure_tls(impl_->tls, options);
  error_code ec;
  const auto address =
      net::ip::make_address(options.address == "localhost" ? "127.0.0.1" : options.address, ec);
  if (ec) throw std::runtime_error("'" + options.address + "' is not an IP address to listen on");
  const tcp::endpoint ep(address, options.port);
  auto& a = impl_->acceptor;
  a.open(ep.protocol(), ec);
  if (!ec) a.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) a.bind(ep, ec);
  if (!ec) a.listen(net::socket_base::max_listen_connections, ec);
  if (ec)
    throw std::runtime_error("cannot listen on " + options.address + ":" + std::to_string(options.port) +
                             ": " + ec.message());
  impl_->accept();
}

Server::~Server() {
  stop();
  for (auto& t : impl_->threads)
    if (t.joinable()) t.join();
  impl_->workers.join();
}

std::uint16_t Server::port() const { return impl_->acceptor.local_endpoint().port(); }

void Server::start() {
  for (int i = 0; i < std::max(1, impl_->options.io_threads); ++i)
    impl_->threads.emplace_back([this] { impl_->ioc.run(); });
}

void Server::run() {
  for (int i = 1; i < std::max(1, impl_->options.io_threads); ++i)
    impl_->threads.emplace_back([this] { impl_->ioc.run(); });
  impl_->ioc.run();
}

void Server::stop() {
  net::post(impl_->ioc, [this] {
    error_code ignored;
    impl_->acceptor.close(ignored);
  });
  impl_->ioc.stop();
}

const ServerStats& Server::stats() const { return impl_->stats; }

}  // namespace armtrack::portal
