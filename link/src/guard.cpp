#include <armtrack/link/guard.hpp>
#include <armtrack/link/tcp_nodelay.hpp>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace armtrack::link {

namespace {

using Clock = std::chrono::steady_clock;

/// Bytes waiting to be written to one socket.
struct Outbox {
  std::vector<std::uint8_t> data;
  std::size_t offset = 0;
  std::size_t size() const { return data.size() - offset; }
  void append(const std::uint8_t* p, std::size_t n) {
    if (offset > 0 && offset >= data.size() / 2) {
      data.erase(data.begin(), data.begin() + static_cast<std::ptrdiff_t>(offset));
      offset = 0;
    }
    data.insert(data.end(), p, p + n);
  }
  /// Writes what it can; false on an error other than "try again".
  bool flush(int fd) {
    while (size() > 0) {
      const ssize_t n = ::send(fd, data.data() + offset, size(), MSG_NOSIGNAL);
      if (n < 0) return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
      offset += static_cast<std::size_t>(n);
    }
    data.clear();
    offset = 0;
    return true;
  }
};

struct Conn {
  std::uint64_t id = 0;
  int client = -1, backend = -1;
  std::string peer, address;
  std::vector<std::uint8_t> in;  // from the home: at most one message not yet whole
  Outbox to_backend, to_client;
  bool backend_up = false, first_ok = false, reading = true;
  Clock::time_point opened, started, last;
};

std::string peer_of(const sockaddr_storage& a, std::string& address) {
  char host[INET6_ADDRSTRLEN] = "?";
  int port = 0;
  if (a.ss_family == AF_INET) {
    const auto* s = reinterpret_cast<const sockaddr_in*>(&a);
    inet_ntop(AF_INET, &s->sin_addr, host, sizeof host);
    port = ntohs(s->sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto* s = reinterpret_cast<const sockaddr_in6*>(&a);
    inet_ntop(AF_INET6, &s->sin6_addr, host, sizeof host);
    port = ntohs(s->sin6_port);
  }
  address = host;
  return address + ":" + std::to_string(port);
}

int listen_on(const std::string& host, std::int64_t port) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* res = nullptr;
  if (const int rc = ::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &res); rc != 0)
    throw std::runtime_error("guard: cannot resolve the listen address '" + host + "': " + gai_strerror(rc));
  const int fd = ::socket(res->ai_family, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (fd < 0 || ::bind(fd, res->ai_addr, res->ai_addrlen) != 0 || ::listen(fd, 128) != 0) {
    const std::string why = std::strerror(errno);
    ::freeaddrinfo(res);
    if (fd >= 0) ::close(fd);
    throw std::runtime_error("guard: cannot listen on " + host + ":" + std::to_string(port) + ": " + why);
  }
  ::freeaddrinfo(res);
  return fd;
}

}  // namespace

struct Guard::Impl {
  GuardOptions o;
  Log log;
  int listener = -1, ep = -1;
  std::atomic<bool> stop{false};
  std::thread thread;
  mutable std::mutex stats_mutex;
  GuardStats stats;
  std::map<std::uint64_t, Conn> conns;
  std::map<std::string, int> per_address;
  struct Said {
    Clock::time_point t{};
    std::uint64_t more = 0;  // closed since without a line
  };
  std::map<std::string, Said> said;  // last log line per address (one per 10 s: a scan does not flood it)
  std::uint64_t next_id = 1;

  Impl(GuardOptions opts, Log l) : o(std::move(opts)), log(std::move(l)) {
    listener = listen_on(o.listen_host, o.port);
    ep = ::epoll_create1(EPOLL_CLOEXEC);
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.u64 = 0;
    ::epoll_ctl(ep, EPOLL_CTL_ADD, listener, &ev);
    thread = std::thread([this] { run(); });
  }
  ~Impl() {
    stop = true;
    if (thread.joinable()) thread.join();
    for (auto& [id, c] : conns) {
      if (c.client >= 0) ::close(c.client);
      if (c.backend >= 0) ::close(c.backend);
    }
    ::close(listener);
    ::close(ep);
  }

  void count(std::uint64_t GuardStats::*field, std::uint64_t n = 1) {
    std::lock_guard lk(stats_mutex);
    stats.*field += n;
  }

  void say(const Conn& c, const std::string& what) {
    const auto now = Clock::now();
    auto& s = said[c.address];
    if (s.t != Clock::time_point{} && now - s.t < std::chrono::seconds(10)) {
      ++s.more;
      return;
    }
    log("guard: closed the connection from " + c.peer + ": " + what +
        (s.more ? " (and " + std::to_string(s.more) + " more from that address in the 10 s before)" : ""));
    s = {now, 0};
  }

  void watch(int fd, std::uint64_t tag, std::uint32_t events, bool add) {
    epoll_event ev{};
    ev.events = events;
    ev.data.u64 = tag;
    ::epoll_ctl(ep, add ? EPOLL_CTL_ADD : EPOLL_CTL_MOD, fd, &ev);
  }
  void rearm(Conn& c) {
    watch(c.client, c.id << 1, (c.reading ? EPOLLIN : 0u) | (c.to_client.size() ? EPOLLOUT : 0u), false);
    if (c.backend >= 0)
      watch(c.backend, (c.id << 1) | 1, EPOLLIN | (c.to_backend.size() || !c.backend_up ? EPOLLOUT : 0u),
            false);
  }

  void close(std::uint64_t id, std::uint64_t GuardStats::*why, const std::string& words) {
    auto it = conns.find(id);
    if (it == conns.end()) return;
    Conn& c = it->second;
    if (!words.empty()) say(c, words);
    if (c.client >= 0) ::close(c.client);
    if (c.backend >= 0) ::close(c.backend);
    if (--per_address[c.address] <= 0) per_address.erase(c.address);
    conns.erase(it);
    count(why);
    std::lock_guard lk(stats_mutex);
    --stats.open;
  }

  void accept_all();
  bool connect_backend(Conn& c);
  void from_client(Conn& c);
  void from_backend(Conn& c);
  void timers();
  void run();
};

void Guard::Impl::accept_all() {
  while (true) {
    sockaddr_storage a{};
    socklen_t len = sizeof a;
    const int fd = ::accept4(listener, reinterpret_cast<sockaddr*>(&a), &len, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;
    Conn c;
    c.peer = peer_of(a, c.address);
    const bool full = static_cast<std::int64_t>(conns.size()) >= o.max_connections;
    if (full || per_address[c.address] >= o.max_per_address) {
      ::close(fd);
      if (per_address[c.address] == 0) per_address.erase(c.address);
      say(c, full ? "too many connections open" : "too many connections from that address");
      count(&GuardStats::refused);
      continue;
    }
    // What Cyclone sends back (acknowledgements, heartbeats) goes at once, as on its own sockets.
    set_tcp_nodelay(fd);
    c.id = next_id++;
    c.client = fd;
    c.opened = c.last = Clock::now();
    ++per_address[c.address];
    watch(fd, c.id << 1, EPOLLIN, true);
    conns.emplace(c.id, std::move(c));
    count(&GuardStats::accepted);
    count(&GuardStats::open);
  }
}

bool Guard::Impl::connect_backend(Conn& c) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(o.backend_port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  set_tcp_nodelay(fd);
  if (fd < 0 || (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 && errno != EINPROGRESS)) {
    if (fd >= 0) ::close(fd);
    return false;
  }
  c.backend = fd;
  watch(fd, (c.id << 1) | 1, EPOLLIN | EPOLLOUT, true);
  return true;
}

void Guard::Impl::from_client(Conn& c) {
  std::uint8_t buf[65536];
  while (c.reading) {
    const ssize_t n = ::recv(c.client, buf, sizeof buf, 0);
    if (n == 0) return close(c.id, &GuardStats::closed_by_peer, "");
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      return close(c.id, &GuardStats::closed_by_peer, "");
    }
    count(&GuardStats::bytes_in, static_cast<std::uint64_t>(n));
    c.last = Clock::now();
    if (c.in.empty()) c.started = c.last;
    c.in.insert(c.in.end(), buf, buf + n);
    // Whole messages go on to Cyclone; a partial one waits here, never in Cyclone's receive thread.
    while (!c.in.empty()) {
      const FrameCheck f = check_frame(c.in.data(), c.in.size(), static_cast<std::size_t>(o.max_message));
      if (f.status == FrameCheck::kBad) return close(c.id, &GuardStats::closed_not_dds, f.why);
      if (f.status == FrameCheck::kNeedMore) break;
      c.to_backend.append(c.in.data(), f.length);
      c.in.erase(c.in.begin(), c.in.begin() + static_cast<std::ptrdiff_t>(f.length));
      c.started = c.last;
      count(&GuardStats::messages);
      if (!c.first_ok) {
        c.first_ok = true;
        if (!connect_backend(c))
          return close(c.id, &GuardStats::closed_by_peer, "the hospital's DDS listener is not up");
      }
    }
    if (static_cast<std::int64_t>(c.to_backend.size()) > o.max_buffer) c.reading = false;  // Cyclone is slow
  }
  if (c.backend_up && !c.to_backend.flush(c.backend)) return close(c.id, &GuardStats::closed_by_peer, "");
  rearm(c);
}

void Guard::Impl::from_backend(Conn& c) {
  std::uint8_t buf[65536];
  while (true) {
    const ssize_t n = ::recv(c.backend, buf, sizeof buf, 0);
    if (n == 0) return close(c.id, &GuardStats::closed_by_peer, "");
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      return close(c.id, &GuardStats::closed_by_peer, "");
    }
    c.to_client.append(buf, static_cast<std::size_t>(n));
    count(&GuardStats::bytes_out, static_cast<std::uint64_t>(n));
    if (static_cast<std::int64_t>(c.to_client.size()) > o.max_buffer)
      return close(c.id, &GuardStats::closed_overflow,
                   "it does not read what the hospital sends (" + std::to_string(c.to_client.size()) +
                       " bytes waiting): closed before the hospital has to wait for it");
  }
  if (!c.to_client.flush(c.client)) return close(c.id, &GuardStats::closed_by_peer, "");
  rearm(c);
}

void Guard::Impl::timers() {
  const auto now = Clock::now();
  std::vector<std::pair<std::uint64_t, int>> expired;  // 0 slow first, 1 slow message, 2 idle
  for (const auto& [id, c] : conns) {
    if (!c.first_ok && now - c.opened > std::chrono::duration<double>(o.first_message_s))
      expired.push_back({id, 0});
    else if (!c.in.empty() && now - c.started > std::chrono::duration<double>(o.message_s))
      expired.push_back({id, 1});
    else if (now - c.last > std::chrono::duration<double>(o.idle_s))
      expired.push_back({id, 2});
  }
  for (const auto& [id, kind] : expired) {
    const std::size_t pending = conns[id].in.size();
    if (kind == 0)
      close(id, &GuardStats::closed_slow,
            pending ? "no whole DDS message within " + std::to_string(o.first_message_s) + " s (" +
                          std::to_string(pending) + " bytes of one)"
                    : "");  // a port scan or a probe: connected, said nothing
    else if (kind == 1)
      close(id, &GuardStats::closed_slow,
            "a DDS message came too slowly (" + std::to_string(pending) + " bytes in " +
                std::to_string(o.message_s) + " s)");
    else
      close(id, &GuardStats::closed_idle, "");
  }
}

void Guard::Impl::run() {
  epoll_event events[64];
  auto next_timers = Clock::now();
  while (!stop) {
    const int n = ::epoll_wait(ep, events, 64, 200);
    for (int i = 0; i < n; ++i) {
      const std::uint64_t tag = events[i].data.u64;
      if (tag == 0) {
        accept_all();
        continue;
      }
      auto it = conns.find(tag >> 1);
      if (it == conns.end()) continue;
      Conn& c = it->second;
      const bool backend = tag & 1;
      if (backend && !c.backend_up && (events[i].events & EPOLLOUT)) {
        int err = 0;
        socklen_t len = sizeof err;
        ::getsockopt(c.backend, SOL_SOCKET, SO_ERROR, &err, &len);
        if (err != 0) {
          close(c.id, &GuardStats::closed_by_peer, "the hospital's DDS listener is not up");
          continue;
        }
        c.backend_up = true;
      }
      if (backend) {
        if (events[i].events & (EPOLLIN | EPOLLHUP | EPOLLERR)) from_backend(c);
        if (conns.count(tag >> 1) && c.backend_up) {
          if (!c.to_backend.flush(c.backend))
            close(c.id, &GuardStats::closed_by_peer, "");
          else {
            if (!c.reading && static_cast<std::int64_t>(c.to_backend.size()) <= o.max_buffer / 2)
              c.reading = true;
            rearm(c);
          }
        }
      } else {
        if (events[i].events & (EPOLLIN | EPOLLHUP | EPOLLERR)) from_client(c);
        if (conns.count(tag >> 1) && (events[i].events & EPOLLOUT)) {
          if (!c.to_client.flush(c.client))
            close(c.id, &GuardStats::closed_by_peer, "");
          else
            rearm(c);
        }
      }
    }
    if (Clock::now() >= next_timers) {
      next_timers = Clock::now() + std::chrono::milliseconds(200);
      timers();
    }
  }
}

Guard::Guard(GuardOptions o, Log log) : impl_(std::make_unique<Impl>(std::move(o), std::move(log))) {}
Guard::~Guard() = default;

GuardStats Guard::stats() const {
  std::lock_guard lk(impl_->stats_mutex);
  return impl_->stats;
}

}  // namespace armtrack::link
