#include "testbed.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace armtrack::wanemu {

namespace {

std::string shape_text(const Shape& up, const Shape& down) {
  char b[256];
  std::snprintf(b, sizeof b, "delay=%g,jitter=%g,loss=%g,up=%g,down=%g,queue=%zu", up.delay_ms, up.jitter_ms,
                up.loss, up.rate_kbit, down.rate_kbit, up.queue_bytes);
  return b;
}

void must(const std::string& cmd) {
  int rc = 0;
  const std::string out = Testbed::shell(cmd, &rc);
  if (rc != 0) throw std::runtime_error("testbed: '" + cmd + "' failed: " + out);
}

}  // namespace

std::string Testbed::shell(const std::string& cmd, int* rc) {
  std::string out;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  std::array<char, 4096> buf{};
  while (p && std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int st = p ? ::pclose(p) : -1;
  if (rc) *rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

std::string Testbed::unavailable() {
  if (::geteuid() != 0) return "network namespaces need root (ip netns)";
  int rc = 0;
  shell("command -v ip", &rc);
  if (rc != 0) return "no `ip` command (package iproute2)";
  shell("command -v nft", &rc);
  if (rc != 0) return "no `nft` command (package nftables) for the homes' NAT routers";
  if (::access("/dev/net/tun", R_OK | W_OK) != 0) return "no /dev/net/tun for the emulated links";
  const std::string probe = "lkprobe" + std::to_string(::getpid());
  shell("ip netns add " + probe, &rc);
  if (rc != 0) return "cannot make a network namespace here (ip netns add failed)";
  shell("ip netns del " + probe);
  return {};
}

Testbed::Testbed(TestbedOptions o) : o_(std::move(o)) {
  if (o_.prefix.empty()) o_.prefix = "lk" + std::to_string(::getpid() % 100000);
  // A Unix socket's path holds 107 bytes at most: a short one of its own, not inside work_dir.
  control_path_ = "/tmp/" + o_.prefix + "-wanemu.sock";
  try {
    up();
  } catch (...) {
    down();
    throw;
  }
}

Testbed::~Testbed() { down(); }

void Testbed::down() {
  if (emulator_pid_ > 0) {
    ::kill(emulator_pid_, SIGTERM);
    int st = 0;
    ::waitpid(emulator_pid_, &st, 0);
    emulator_pid_ = -1;
  }
  ::unlink(control_path_.c_str());
  shell("ip netns del " + hospital_ns());
  shell("ip netns del " + wan_ns());
  for (int k = 1; k <= o_.homes; ++k) {
    shell("ip netns del " + nat_ns(k));
    shell("ip netns del " + home_ns(k));
  }
}

std::vector<std::string> Testbed::in(const std::string& ns, std::vector<std::string> argv) const {
  static const std::string ip = [] {
    for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"})
      if (::access(p, X_OK) == 0) return std::string(p);
    return std::string("ip");
  }();
  argv.insert(argv.begin(), {ip, "netns", "exec", ns});
  return argv;
}

void Testbed::up() {
  const std::string& p = o_.prefix;
  for (const auto& ns : {hospital_ns(), wan_ns()}) must("ip netns add " + ns);
  for (int k = 1; k <= o_.homes; ++k) {
    must("ip netns add " + nat_ns(k));
    must("ip netns add " + home_ns(k));
  }
  // The emulator makes each uplink's two TAP ends; then every namespace gets its addresses.
  std::vector<std::string> argv = {o_.emulator, "--control", control_path_};
  for (int k = 1; k <= o_.homes; ++k)
    argv.insert(argv.end(), {"--link", "home" + std::to_string(k) + ":" + nat_ns(k) + ":wan0:" + wan_ns() +
                                           ":" + wan_side(k) + ":" + shape_text(o_.up, o_.down)});
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, (o_.work_dir + "/wanemu.log").c_str(),
                                   O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (posix_spawn(&emulator_pid_, argv[0].c_str(), &fa, nullptr, args.data(), environ) != 0)
    throw std::runtime_error("testbed: cannot start " + argv[0]);
  posix_spawn_file_actions_destroy(&fa);
  for (int i = 0; i < 100 && !std::filesystem::exists(control_path_); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (!std::filesystem::exists(control_path_))
    throw std::runtime_error("testbed: the emulator did not start (see " + o_.work_dir + "/wanemu.log)");
  const std::string wan = "ip -n " + wan_ns() + " ";
  must("ip link add " + p + "h0a netns " + hospital_ns() + " type veth peer name " + p + "h0b netns " +
       wan_ns());
  must("ip -n " + hospital_ns() + " link set " + p + "h0a name wan0");
  must(wan + "link set " + p + "h0b name hosp0");
  must("ip -n " + hospital_ns() + " addr add 10.77.0.2/24 dev wan0");
  must(wan + "addr add 10.77.0.1/24 dev hosp0");
  for (const auto& ns : {hospital_ns(), wan_ns()}) must("ip -n " + ns + " link set lo up");
  must("ip -n " + hospital_ns() + " link set wan0 up");
  must(wan + "link set hosp0 up");
  must("ip -n " + hospital_ns() + " route add default via 10.77.0.1");
  must("ip netns exec " + wan_ns() + " sysctl -qw net.ipv4.ip_forward=1");
  for (int k = 1; k <= o_.homes; ++k) {
    const std::string nat = "ip -n " + nat_ns(k) + " ", home = "ip -n " + home_ns(k) + " ";
    const std::string net = "10.77." + std::to_string(k) + ".";
    must(nat + "addr add " + net + "2/24 dev wan0");
    must(wan + "addr add " + net + "1/24 dev " + wan_side(k));
    must(nat + "link set wan0 up");
    must(wan + "link set " + wan_side(k) + " up");
    must(nat + "link set lo up");
    must(nat + "route add default via " + net + "1");
    const std::string va = p + "l" + std::to_string(k) + "a", vb = p + "l" + std::to_string(k) + "b";
    must("ip link add " + va + " netns " + home_ns(k) + " type veth peer name " + vb + " netns " + nat_ns(k));
    must(home + "link set " + va + " name lan0");
    must(nat + "link set " + vb + " name lan0");
    must(home + "addr add 192.168.1.2/24 dev lan0");
    must(nat + "addr add 192.168.1.1/24 dev lan0");
    must(home + "link set lo up");
    must(home + "link set lan0 up");
    must(nat + "link set lan0 up");
    must(home + "route add default via 192.168.1.1");
    must("ip netns exec " + nat_ns(k) + " sysctl -qw net.ipv4.ip_forward=1");
    // A home router: what leaves by the WAN side leaves with the router's address (masquerade).
    const std::string rules = o_.work_dir + "/nat.nft";
    std::ofstream(rules)
        << "table ip nat {\n  chain postrouting {\n    type nat hook postrouting priority srcnat;\n"
           "    oifname \"wan0\" masquerade\n  }\n}\n";
    must("ip netns exec " + nat_ns(k) + " nft -f " + rules);
  }
}

void Testbed::control(const std::string& line, std::string* reply) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, control_path_.c_str(), sizeof a.sun_path - 1);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    throw std::runtime_error("testbed: the emulator's control socket does not answer");
  }
  const std::string out = line + "\n";
  (void)!::write(fd, out.data(), out.size());
  std::string in;
  char buf[4096];
  for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;) in.append(buf, static_cast<std::size_t>(n));
  ::close(fd);
  if (reply) *reply = in;
}

void Testbed::cut(int k, bool on) { control("cut home" + std::to_string(k) + (on ? " on" : " off")); }

std::string Testbed::stats() {
  std::string s;
  control("stats", &s);
  return s;
}

}  // namespace armtrack::wanemu
