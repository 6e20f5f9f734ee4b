#include "bind_loopback.hpp"

#include <arpa/inet.h>
#include <dlfcn.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace {
std::atomic<int> g_port{0};
using BindFn = int (*)(int, const sockaddr*, socklen_t);
}  // namespace

extern "C" int bind(int fd, const sockaddr* addr, socklen_t len) {
  static const BindFn real = reinterpret_cast<BindFn>(dlsym(RTLD_NEXT, "bind"));
  const int port = g_port.load();
  if (port > 0 && addr != nullptr && addr->sa_family == AF_INET && len >= sizeof(sockaddr_in)) {
    sockaddr_in a = *reinterpret_cast<const sockaddr_in*>(addr);
    if (a.sin_addr.s_addr == htonl(INADDR_ANY) && ntohs(a.sin_port) == port) {
      a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      return real(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
    }
  }
  return real(fd, addr, len);
}

namespace armtrack::hospital {

void bind_loopback_only(int port) { g_port = port; }

bool listens_beyond_loopback(int port) {
  // /proc/net/tcp{,6}: "sl local_address rem_address st ..." with addresses as hex ADDR:PORT, st 0A = LISTEN.
  for (const char* file : {"/proc/net/tcp", "/proc/net/tcp6"}) {
    std::ifstream in(file);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::istringstream s(line);
      std::string sl, local, remote, state;
      s >> sl >> local >> remote >> state;
      const auto colon = local.rfind(':');
      if (state != "0A" || colon == std::string::npos) continue;
      if (std::stoi(local.substr(colon + 1), nullptr, 16) != port) continue;
      const std::string addr = local.substr(0, colon);
      const bool loop4 = addr == "0100007F";
      const bool loop6 = addr == "00000000000000000000000001000000";
      if (!loop4 && !loop6) return true;
    }
  }
  return false;
}

}  // namespace armtrack::hospital
