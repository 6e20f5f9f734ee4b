// The foxglove.websocket.v1 server on Boost.Beast (see ws_server.hpp). One io_context thread does all
// socket work; publish() only appends to a client's queue under that client's mutex and posts a
// send when none is in flight.
#include "ws_server.hpp"

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <thread>

namespace armtrack::bridge {
namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Json = nlohmann::json;

namespace {
constexpr const char* kSubprotocol = "foxglove.websocket.v1";

/// One message waiting for a client: text (control, never dropped) or binary messageData.
struct Outgoing {
  bool text = false;
  std::string control;
  std::uint32_t subscription = 0;
  std::uint64_t receive_ns = 0;
  std::shared_ptr<const std::string> payload;
};
}  // namespace

class Client : public std::enable_shared_from_this<Client> {
 public:
  Client(tcp::socket socket, Server::Impl& server) : ws_(std::move(socket)), server_(server) {
    beast::error_code ec;
    const auto ep = ws_.next_layer().socket().remote_endpoint(ec);
    peer_ = ec ? "?" : ep.address().to_string() + ":" + std::to_string(ep.port());
  }
  void start();
  /// From any thread: queue a messageData for the subscriptions of `channel`.
  void offer(std::uint32_t channel, std::uint64_t receive_ns,
             const std::shared_ptr<const std::string>& payload);
  void send_text(std::string text);
  bool wants(std::uint32_t channel) const {
    std::lock_guard lk(mutex_);
    for (const auto& [id, ch] : subscriptions_)
      if (ch == channel) return true;
    return false;
  }
  ClientStats stats() const {
    std::lock_guard lk(mutex_);
    return {peer_, subscriptions_.size(), sent_, dropped_};
  }
  void close() {
    asio::post(ws_.get_executor(), [self = shared_from_this()] {
      beast::error_code ec;
      self->ws_.next_layer().socket().close(ec);
    });
  }

 private:
  void read();
  void on_text(const std::string& text);
  void kick();  // on the io thread: start a write when none is in flight
  void status(int level, const std::string& message) {
    send_text(Json{{"op", "status"}, {"level", level}, {"message", message}}.dump());
  }

  websocket::stream<beast::tcp_stream> ws_;
  Server::Impl& server_;
  std::string peer_;
  beast::flat_buffer in_;
  std::string frame_;  // the message being written
  mutable std::mutex mutex_;
  std::deque<Outgoing> data_;                             // bounded: drop-oldest
  std::deque<std::string> text_;                          // control messages, few
  std::map<std::uint32_t, std::uint32_t> subscriptions_;  // subscription id -> channel id
  bool writing_ = false, open_ = false;
  std::uint64_t sent_ = 0, dropped_ = 0, dropped_told_ = 0;
  std::chrono::steady_clock::time_point told_at_{};
};

struct Server::Impl {
  ServerOptions options;
  std::vector<ChannelInfo> channels;
  asio::io_context io{1};
  tcp::acceptor acceptor{io};
  std::thread thread;
  mutable std::mutex mutex;
  std::set<std::shared_ptr<Client>> clients;

  std::string server_info() const {
    return Json{{"op", "serverInfo"},
                {"name", options.name},
                {"capabilities", Json::array()},
                {"supportedEncodings", Json::array()},
                {"metadata", Json::object()}}
        .dump();
  }
  std::string advertise() const {
    Json list = Json::array();
    for (const auto& c : channels)
      list.push_back({{"id", c.id},
                      {"topic", c.topic},
                      {"encoding", c.encoding},
                      {"schemaName", c.schema_name},
                      {"schema", c.schema},
                      {"schemaEncoding", c.schema_encoding}});
    return Json{{"op", "advertise"}, {"channels", list}}.dump();
  }
  bool known(std::uint32_t channel) const {
    for (const auto& c : channels)
      if (c.id == channel) return true;
    return false;
  }
  void accept();
  void drop(const std::shared_ptr<Client>& c) {
    std::lock_guard lk(mutex);
    clients.erase(c);
  }
};

void Client::start() {
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.read_message_max(1 << 20);  // a subscribe list, not a file
  ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
    res.set(beast::http::field::server, "armtrack foxglove-bridge");
    res.set(beast::http::field::sec_websocket_protocol, kSubprotocol);
  }));
  // Read the upgrade request ourselves to check the subprotocol before accepting.
  auto req = std::make_shared<beast::http::request<beast::http::string_body>>();
  auto buf = std::make_shared<beast::flat_buffer>();
  ws_.next_layer().expires_after(std::chrono::seconds(10));  // a connection that never asks is closed
  beast::http::async_read(
      ws_.next_layer(), *buf, *req, [self = shared_from_this(), req, buf](beast::error_code ec, std::size_t) {
        if (ec) return self->server_.drop(self);
        const auto offered = (*req)[beast::http::field::sec_websocket_protocol];
        if (!websocket::is_upgrade(*req) || offered.find(kSubprotocol) == beast::string_view::npos) {
          // Not a Foxglove client: say so in plain words and close.
          auto res = std::make_shared<beast::http::response<beast::http::string_body>>(
              beast::http::status::bad_request, req->version());
          res->set(beast::http::field::content_type, "text/plain");
          res->body() =
              "armtrack foxglove-bridge speaks the WebSocket subprotocol foxglove.websocket.v1 only\n";
          res->prepare_payload();
          return beast::http::async_write(
              self->ws_.next_layer(), *res, [self, res](beast::error_code, std::size_t) {
                beast::error_code e;
                self->ws_.next_layer().socket().shutdown(tcp::socket::shutdown_send, e);
                self->server_.drop(self);
              });
        }
        self->ws_.next_layer().expires_never();  // the WebSocket's own timeouts (pings) from here on
        self->ws_.async_accept(*req, [self](beast::error_code e) {
          if (e) return self->server_.drop(self);
          {
            std::lock_guard lk(self->mutex_);
            self->open_ = true;
          }
          self->send_text(self->server_.server_info());
          self->send_text(self->server_.advertise());
          self->read();
        });
      });
}

void Client::read() {
  ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
    if (ec) {
      std::lock_guard lk(self->mutex_);
      self->open_ = false;
      self->data_.clear();
      return self->server_.drop(self);
    }
    if (self->ws_.got_text()) self->on_text(beast::buffers_to_string(self->in_.data()));
    self->in_.consume(self->in_.size());
    self->read();
  });
}

void Client::on_text(const std::string& text) {
  const Json j = Json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string())
    return status(2, "expected a JSON object with an \"op\" string, got: " + text.substr(0, 80));
  const std::string op = j["op"];
  try {
    if (op == "subscribe") {
      for (const auto& s : j.at("subscriptions")) {
        const auto id = s.at("id").get<std::uint32_t>(), channel = s.at("channelId").get<std::uint32_t>();
        if (!server_.known(channel)) {
          status(1, "subscribe: no channel " + std::to_string(channel) + " (see the advertise message)");
          continue;
        }
        std::lock_guard lk(mutex_);
        subscriptions_[id] = channel;
      }
    } else if (op == "unsubscribe") {
      std::lock_guard lk(mutex_);
      for (const auto& id : j.at("subscriptionIds")) subscriptions_.erase(id.get<std::uint32_t>());
    } else {
      status(1,
             "this server does not support \"" + op + "\" (it only streams the bus: subscribe, unsubscribe)");
    }
  } catch (const Json::exception& e) {
    status(2, op + ": expected the fields of foxglove.websocket.v1 (" + e.what() + ")");
  }
}

void Client::offer(std::uint32_t channel, std::uint64_t receive_ns,
                   const std::shared_ptr<const std::string>& payload) {
  bool start = false;
  {
    std::lock_guard lk(mutex_);
    if (!open_) return;
    for (const auto& [id, ch] : subscriptions_) {
      if (ch != channel) continue;
      data_.push_back({false, {}, id, receive_ns, payload});
      if (data_.size() > server_.options.queue_per_client) {
        data_.pop_front();
        ++dropped_;
      }
    }
    start = !writing_ && !data_.empty();
    if (start) writing_ = true;
  }
  if (start) asio::post(ws_.get_executor(), [self = shared_from_this()] { self->kick(); });
}

void Client::send_text(std::string text) {
  bool start = false;
  {
    std::lock_guard lk(mutex_);
    text_.push_back(std::move(text));
    start = !writing_;
    if (start) writing_ = true;
  }
  if (start) asio::post(ws_.get_executor(), [self = shared_from_this()] { self->kick(); });
}

// Writes the next queued message (control first); called with writing_ set.
void Client::kick() {
  bool text = false;
  {
    std::lock_guard lk(mutex_);
    if (!text_.empty()) {
      frame_ = std::move(text_.front());
      text_.pop_front();
      text = true;
    } else if (dropped_ > dropped_told_ &&
               std::chrono::steady_clock::now() - told_at_ > std::chrono::seconds(1)) {
      // Tell the client, at most once a second, that it reads too slowly to get everything.
      frame_ =
          Json{{"op", "status"},
               {"level", 1},
               {"message", "this connection reads too slowly: " + std::to_string(dropped_ - dropped_told_) +
                               " older messages dropped (" + std::to_string(dropped_) + " in all)"}}
              .dump();
      dropped_told_ = dropped_;
      told_at_ = std::chrono::steady_clock::now();
      text = true;
    } else if (!data_.empty()) {
      const auto m = std::move(data_.front());
      data_.pop_front();
      frame_.resize(13 + m.payload->size());
      frame_[0] = 1;                                       // messageData
      std::memcpy(frame_.data() + 1, &m.subscription, 4);  // little-endian on x86-64, as the protocol says
      std::memcpy(frame_.data() + 5, &m.receive_ns, 8);
      std::memcpy(frame_.data() + 13, m.payload->data(), m.payload->size());
      ++sent_;
    } else {
      writing_ = false;
      return;
    }
  }
  ws_.text(text);
  ws_.async_write(asio::buffer(frame_), [self = shared_from_this()](beast::error_code ec, std::size_t) {
    if (ec) {
      std::lock_guard lk(self->mutex_);
      self->writing_ = false;
      self->open_ = false;
      self->data_.clear();
      return;
    }
    self->kick();
  });
}

void Server::Impl::accept() {
  acceptor.async_accept(asio::make_strand(io), [this](beast::error_code ec, tcp::socket socket) {
    if (ec) return;  // the acceptor was closed: stopping
    auto c = std::make_shared<Client>(std::move(socket), *this);
    bool full = false;
    {
      std::lock_guard lk(mutex);
      full = clients.size() >= options.max_clients;
      if (!full) clients.insert(c);
    }
    if (!full) c->start();  // else the socket closes with `c`
    accept();
  });
}

Server::Server(ServerOptions options, std::vector<ChannelInfo> channels) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->channels = std::move(channels);
  beast::error_code ec;
  const auto address = asio::ip::make_address(impl_->options.address, ec);
  if (ec) throw std::runtime_error("--address: expected an IP address, got '" + impl_->options.address + "'");
  const tcp::endpoint ep(address, impl_->options.port);
  auto& a = impl_->acceptor;
  a.open(ep.protocol(), ec);
  if (!ec) a.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) a.bind(ep, ec);
  if (!ec) a.listen(asio::socket_base::max_listen_connections, ec);
  if (ec)
    throw std::runtime_error("cannot listen on " + impl_->options.address + ":" +
                             std::to_string(impl_->options.port) + ": " + ec.message());
  impl_->accept();
  impl_->thread = std::thread([this] { impl_->io.run(); });
}

Server::~Server() { stop(); }

void Server::stop() {
  if (!impl_->thread.joinable()) return;
  asio::post(impl_->io, [this] {
    beast::error_code ec;
    impl_->acceptor.close(ec);
    std::lock_guard lk(impl_->mutex);
    for (const auto& c : impl_->clients) c->close();
  });
  impl_->io.stop();
  impl_->thread.join();
  std::lock_guard lk(impl_->mutex);
  impl_->clients.clear();
}

std::uint16_t Server::port() const { return impl_->acceptor.local_endpoint().port(); }

void Server::publish(std::uint32_t channel, std::uint64_t receive_ns,
                     std::shared_ptr<const std::string> payload) {
  std::vector<std::shared_ptr<Client>> to;
  {
    std::lock_guard lk(impl_->mutex);
    to.assign(impl_->clients.begin(), impl_->clients.end());
  }
  for (const auto& c : to) c->offer(channel, receive_ns, payload);
}

bool Server::wanted(std::uint32_t channel) const {
  std::lock_guard lk(impl_->mutex);
  for (const auto& c : impl_->clients)
    if (c->wants(channel)) return true;
  return false;
}

std::vector<ClientStats> Server::clients() const {
  std::vector<ClientStats> out;
  std::lock_guard lk(impl_->mutex);
  for (const auto& c : impl_->clients) out.push_back(c->stats());
  return out;
}

}  // namespace armtrack::bridge
