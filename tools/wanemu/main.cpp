// armtrack-wanemu --link NAME:NS_A:IF_A:NS_B:IF_B[:delay=40,jitter=10,loss=0.02,up=2000] ... --control SOCK
// The link emulator of emulator.hpp, for the link's netns test and benchmark (not a user command).
// Control, one line per connection on the Unix socket SOCK: "cut NAME on|off" and "stats" (JSON of
// every link's counters per direction); SIGTERM ends it.
#include "emulator.hpp"

#include <fcntl.h>
#include <linux/if.h>
#include <linux/if_tun.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <stdexcept>

using namespace armtrack::wanemu;
using Clock = Pipe::Clock;

namespace {

volatile sig_atomic_t g_stop = 0;

// A TAP device named `ifname` inside network namespace `ns` (this process stays in its own).
int tap_in(const std::string& ns, const std::string& ifname) {
  const int self = ::open("/proc/self/ns/net", O_RDONLY | O_CLOEXEC);
  const int target = ::open(("/var/run/netns/" + ns).c_str(), O_RDONLY | O_CLOEXEC);
  if (self < 0 || target < 0)
    throw std::runtime_error("no network namespace " + ns + ": " + std::strerror(errno));
  if (::setns(target, CLONE_NEWNET) != 0)
    throw std::runtime_error("cannot enter " + ns + ": " + std::strerror(errno));
  const int fd = ::open("/dev/net/tun", O_RDWR | O_NONBLOCK | O_CLOEXEC);
  ifreq ifr{};
  ifr.ifr_flags = IFF_TAP | IFF_NO_PI;
  std::strncpy(ifr.ifr_name, ifname.c_str(), IFNAMSIZ - 1);
  const bool ok = fd >= 0 && ::ioctl(fd, TUNSETIFF, &ifr) == 0;
  const std::string why = std::strerror(errno);
  ::setns(self, CLONE_NEWNET);
  ::close(self);
  ::close(target);
  if (!ok) throw std::runtime_error("cannot make TAP " + ifname + " in " + ns + ": " + why);
  return fd;
}

struct Frame {
  Clock::time_point due;
  std::vector<std::uint8_t> bytes;
};

struct Direction {
  int in = -1, out = -1;
  Pipe pipe;
  std::deque<Frame> q;
  Direction(int i, int o, Shape s, std::uint32_t seed) : in(i), out(o), pipe(s, seed) {}
};

struct Link {
  LinkSpec spec;
  bool cut = false;
  std::unique_ptr<Direction> ab, ba;
};

void ingest(Direction& d, bool cut, Clock::time_point now) {
  std::uint8_t buf[65536];
  while (true) {
    const ssize_t n = ::read(d.in, buf, sizeof buf);
    if (n <= 0) return;
    if (!d.pipe.admit(static_cast<std::size_t>(n), now, cut)) continue;
    d.q.push_back({d.pipe.due_of_last(), std::vector<std::uint8_t>(buf, buf + n)});
  }
}

void release(Direction& d, Clock::time_point now) {
  while (!d.q.empty() && d.q.front().due <= now) {
    const auto& f = d.q.front();
    if (::write(d.out, f.bytes.data(), f.bytes.size()) == static_cast<ssize_t>(f.bytes.size()))
      d.pipe.count_sent(f.bytes.size());
    d.q.pop_front();
  }
}

std::string dir_json(const DirStats& s) {
  char b[256];
  std::snprintf(b, sizeof b, "{\"frames\":%llu,\"bytes\":%llu,\"lost\":%llu,\"cut\":%llu,\"overflow\":%llu}",
                static_cast<unsigned long long>(s.frames), static_cast<unsigned long long>(s.bytes),
                static_cast<unsigned long long>(s.lost), static_cast<unsigned long long>(s.cut),
                static_cast<unsigned long long>(s.overflow));
  return b;
}

std::string stats_json(const std::vector<Link>& links) {
  std::string j = "{";
  for (const auto& l : links) {
    if (j.size() > 1) j += ",";
    j += "\"" + l.spec.name + "\":{\"cut\":" + (l.cut ? "true" : "false") +
         ",\"a_to_b\":" + dir_json(l.ab->pipe.stats()) + ",\"b_to_a\":" + dir_json(l.ba->pipe.stats()) + "}";
  }
  return j + "}";
}

std::string command(std::vector<Link>& links, const std::string& line) {
  char name[128] = {}, what[16] = {};
  if (line.rfind("stats", 0) == 0) return stats_json(links);
  if (std::sscanf(line.c_str(), "cut %127s %15s", name, what) == 2)
    for (auto& l : links)
      if (l.spec.name == name) {
        l.cut = std::strcmp(what, "on") == 0;
        std::fprintf(stderr, "wanemu: link %s %s\n", name, l.cut ? "CUT" : "restored");
        return "ok";
      }
  return "error: expected 'stats' or 'cut NAME on|off', got '" + line + "'";
}

int control_socket(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
  ::unlink(path.c_str());
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd, 8) != 0)
    throw std::runtime_error("cannot listen on " + path + ": " + std::strerror(errno));
  return fd;
}

void serve(int ctl, std::vector<Link>& links) {
  const int c = ::accept4(ctl, nullptr, nullptr, SOCK_CLOEXEC);
  if (c < 0) return;
  char buf[256] = {};
  pollfd p{c, POLLIN, 0};
  if (::poll(&p, 1, 1000) == 1) {
    const ssize_t n = ::read(c, buf, sizeof buf - 1);
    std::string line(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    const std::string out = command(links, line) + "\n";
    (void)!::write(c, out.data(), out.size());
  }
  ::close(c);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<Link> links;
  std::string control;
  std::uint32_t seed = 1;
  try {
    for (int i = 1; i + 1 < argc; i += 2) {
      const std::string k = argv[i], v = argv[i + 1];
      if (k == "--link")
        links.push_back({parse_link(v), false, nullptr, nullptr});
      else if (k == "--control")
        control = v;
      else if (k == "--seed")
        seed = static_cast<std::uint32_t>(std::stoul(v));
      else
        throw std::invalid_argument("unknown option " + k);
    }
    if (links.empty()) throw std::invalid_argument("give at least one --link");
    for (auto& l : links) {
      const int a = tap_in(l.spec.a_ns, l.spec.a_if), b = tap_in(l.spec.b_ns, l.spec.b_if);
      l.ab = std::make_unique<Direction>(a, b, l.spec.a_to_b, seed++);
      l.ba = std::make_unique<Direction>(b, a, l.spec.b_to_a, seed++);
    }
    const int ctl = control.empty() ? -1 : control_socket(control);
    struct sigaction sa {};
    sa.sa_handler = [](int) { g_stop = 1; };
    sigaction(SIGTERM, &sa, nullptr);
    sigaction(SIGINT, &sa, nullptr);
    std::fprintf(stderr, "wanemu: %zu link(s) up%s\n", links.size(),
                 control.empty() ? "" : (", control " + control).c_str());
    while (!g_stop) {
      std::vector<pollfd> fds;
      auto next = Clock::now() + std::chrono::milliseconds(50);
      for (auto& l : links)
        for (Direction* d : {l.ab.get(), l.ba.get()}) {
          fds.push_back({d->in, POLLIN, 0});
          if (!d->q.empty() && d->q.front().due < next) next = d->q.front().due;
        }
      if (ctl >= 0) fds.push_back({ctl, POLLIN, 0});
      const auto wait_us = std::chrono::duration_cast<std::chrono::microseconds>(next - Clock::now()).count();
      timespec ts{0, static_cast<long>(std::max<long long>(0, wait_us) * 1000)};
      ::ppoll(fds.data(), fds.size(), &ts, nullptr);
      const auto now = Clock::now();
      std::size_t i = 0;
      for (auto& l : links)
        for (Direction* d : {l.ab.get(), l.ba.get()})
          if (fds[i++].revents & POLLIN) ingest(*d, l.cut, now);
      if (ctl >= 0 && (fds.back().revents & POLLIN)) serve(ctl, links);
      const auto t = Clock::now();
      for (auto& l : links) {
        release(*l.ab, t);
        release(*l.ba, t);
      }
    }
    std::fprintf(stderr, "wanemu: %s\n", stats_json(links).c_str());
    if (!control.empty()) ::unlink(control.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack-wanemu: %s\n", e.what());
    return 2;
  }
  return 0;
}
