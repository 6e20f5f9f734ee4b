#include <armtrack/link/tcp_nodelay.hpp>

#include <dirent.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>

#include <cstdlib>

namespace armtrack::link {

namespace {

int port_of(const sockaddr_storage& a) {
  if (a.ss_family == AF_INET) return ntohs(reinterpret_cast<const sockaddr_in&>(a).sin_port);
  if (a.ss_family == AF_INET6) return ntohs(reinterpret_cast<const sockaddr_in6&>(a).sin6_port);
  return -1;
}

bool is_tcp_on(int fd, int port) {
  int type = 0;
  socklen_t len = sizeof type;
  if (::getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &len) != 0 || type != SOCK_STREAM) return false;
  sockaddr_storage local{}, peer{};
  socklen_t ll = sizeof local, pl = sizeof peer;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &ll) != 0) return false;
  if (local.ss_family != AF_INET && local.ss_family != AF_INET6) return false;
  if (port_of(local) == port) return true;
  return ::getpeername(fd, reinterpret_cast<sockaddr*>(&peer), &pl) == 0 && port_of(peer) == port;
}

}  // namespace

bool set_tcp_nodelay(int fd) {
  const int on = 1;
  return ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &on, sizeof on) == 0;
}

std::size_t set_tcp_nodelay_on_port(int port) {
  DIR* d = ::opendir("/proc/self/fd");
  if (d == nullptr) return 0;
  const int own = ::dirfd(d);
  std::size_t set = 0;
  while (const dirent* e = ::readdir(d)) {
    char* end = nullptr;
    const long fd = std::strtol(e->d_name, &end, 10);
    if (end == e->d_name || *end != '\0' || fd == own || !is_tcp_on(static_cast<int>(fd), port)) continue;
    int on = 0;
    socklen_t len = sizeof on;
    if (::getsockopt(static_cast<int>(fd), IPPROTO_TCP, TCP_NODELAY, &on, &len) != 0 || on != 0) continue;
    if (set_tcp_nodelay(static_cast<int>(fd))) ++set;
  }
  ::closedir(d);
  return set;
}

}  // namespace armtrack::link
