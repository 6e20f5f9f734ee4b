// The link across a small internet the test makes itself (tools/wanemu/testbed.hpp): three homes,
// each behind its own NAT router, on emulated uplinks of 40 +- 10 ms, 2 % loss, 2 Mbit/s; a WAN and
// a hospital namespace. Sessions of 3 minutes in real time (the WAN's timing is what is tested, so
// nothing is sped up); one home's uplink cut for 60 s mid-session; the hospital stopped and started
// once; a third home opening its session while the hospital is down; refused homes beside them.
// Skipped, with the reason, where network namespaces cannot be made.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "io/test_dir.hpp"
#include "link_fixture.hpp"
#include "testbed.hpp"

namespace armtrack::link::testing {
namespace {
using namespace std::chrono_literals;
using io::testing::TempDir;
using wanemu::Testbed;

const char* const kPatients[] = {"pat-ALPHA-7731", "pat-BRAVO-7732", "pat-CHARLIE-7733"};
constexpr int kPort = 7400;

wanemu::TestbedOptions wan(const std::string& dir, int homes) {
  wanemu::TestbedOptions o;
  o.homes = homes;
  o.up = {40.0, 10.0, 0.02, 2000.0, 64 * 1024};
  o.down = {40.0, 10.0, 0.02, 0.0, 64 * 1024};
  o.emulator = bin("wanemu");
  o.work_dir = dir;
  return o;
}

// Runs `fn` on a thread inside network namespace `ns` (a thread may enter one; the process stays).
template <class Fn>
void in_ns(const std::string& ns, Fn&& fn) {
  std::thread t([&] {
    const int fd = ::open(("/var/run/netns/" + ns).c_str(), O_RDONLY | O_CLOEXEC);
    ASSERT_GE(fd, 0) << ns;
    ASSERT_EQ(::setns(fd, CLONE_NEWNET), 0) << ns;
    ::close(fd);
    fn();
  });
  t.join();
}

/// True when a TCP connection from `from` to ip:port opens within 3 s (nothing is made to listen).
bool reachable(const std::string& from, const char* ip, int port) {
  bool ok = false;
  in_ns(from, [&] {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    ::inet_pton(AF_INET, ip, &a.sin_addr);
    ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    pollfd p{fd, POLLOUT, 0};
    int err = 1;
    socklen_t len = sizeof err;
    ok = ::poll(&p, 1, 3000) == 1 && ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) == 0 && err == 0;
    ::close(fd);
  });
  return ok;
}

/// Milliseconds a TCP connect from `from` to a listener at `ip`:`port` in `to` took (one round trip),
/// or -1 when it did not connect within 3 s.
double connect_ms(const std::string& from, const std::string& to, const char* ip, int port) {
  int listener = -1;
  in_ns(to, [&] {
    listener = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const int one = 1;
    ::setsockopt(listener, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    ::inet_pton(AF_INET, ip, &a.sin_addr);
    ASSERT_EQ(::bind(listener, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    ::listen(listener, 4);
  });
  double ms = -1;
  in_ns(from, [&] {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    ::inet_pton(AF_INET, ip, &a.sin_addr);
    const auto t0 = std::chrono::steady_clock::now();
    ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    pollfd p{fd, POLLOUT, 0};
    int err = 1;
    socklen_t len = sizeof err;
    if (::poll(&p, 1, 3000) == 1 && ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) == 0 && err == 0)
      ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ::close(fd);
  });
  ::close(listener);
  return ms;
}

TEST(LinkNetns, homes_reach_the_hospital_only_through_their_nat_on_the_emulated_uplink) {
  if (const auto why = Testbed::unavailable(); !why.empty()) GTEST_SKIP() << why;
  TempDir dir;
  Testbed tb(wan(dir.path().string(), 2));
  // A connect takes one round trip: twice the one-way 40 +- 10 ms (a SYN the 2 % loss takes costs 1 s).
  std::vector<double> rtt;
  for (int i = 0; i < 7; ++i)
    rtt.push_back(connect_ms(tb.home_ns(1), tb.hospital_ns(), Testbed::kHospitalIp, 7600 + i));
  std::sort(rtt.begin(), rtt.end());
  EXPECT_GT(rtt[3], 55.0);
  EXPECT_LT(rtt[3], 130.0);
  // The hospital cannot reach into a home (its private address is behind the NAT).
  EXPECT_LT(connect_ms(tb.hospital_ns(), tb.home_ns(1), "192.168.1.2", 7610), 0.0);
  tb.cut(1, true);
  EXPECT_LT(connect_ms(tb.home_ns(1), tb.hospital_ns(), Testbed::kHospitalIp, 7611), 0.0)
      << "the cut uplink carried it";
  tb.cut(1, false);
  EXPECT_GT(connect_ms(tb.home_ns(2), tb.hospital_ns(), Testbed::kHospitalIp, 7612), 0.0);
  EXPECT_NE(tb.stats().find("\"home1\""), std::string::npos);
}

}  // namespace
}  // namespace armtrack::link::testing

namespace armtrack::link::testing {
namespace {

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// The little-endian bytes of a double, as an unencrypted CDR sample would carry it.
std::string bytes_of(double v) {
  std::string b(8, '\0');
  std::memcpy(b.data(), &v, 8);
  return b;
}

struct Site {
  std::string dir, pki, hospital_db, status_file, delay_log, hospital_log, monitor_log;
  Testbed& tb;
  Process hospital, monitor;
  Site(const std::string& d, Testbed& t)
      : dir(d),
        pki(d + "/pki"),
        hospital_db(d + "/hospital.db"),
        status_file(d + "/status.json"),
        delay_log(d + "/delays.csv"),
        hospital_log(d + "/hospital.log"),
        monitor_log(d + "/monitor.jsonl"),
        tb(t) {}

  void start_hospital() {
    hospital = start("hospital",
                     tb.in(tb.hospital_ns(),
                           {bin("hospital"), "--pki", pki, "--db", hospital_db, "--port",
                            std::to_string(kPort), "--status-file", status_file, "--delay-log", delay_log}),
                     hospital_log, {{"CYCLONEDDS_URI", bus_config(dir + "/hospital-bus.xml", 0)}});
  }
  void start_monitor() {
    monitor = start(
        "monitor",
        tb.in(tb.hospital_ns(), {bin("monitor"), "--site", "hospital", "--json", "--patient", kPatients[0]}),
        monitor_log, {{"CYCLONEDDS_URI", bus_config(dir + "/hospital-bus.xml", 0)}});
  }
  Process home(int k, double session_s) {
    const std::string p = kPatients[k - 1], d = dir + "/home" + std::to_string(k);
    return start(
        "home" + std::to_string(k),
        tb.in(tb.home_ns(k), wanemu::home_command(p, pki + "/homes/" + p, kPort, d, session_s, k, 300)),
        d + ".log", {{"CYCLONEDDS_URI", bus_config(dir + "/home-bus.xml", 0)}});
  }
  /// A home link alone (for the refused homes), with the bundle `bundle`.
  Process link_only(int k, const std::string& name, const std::string& patient, const std::string& bundle) {
    return start(name,
                 tb.in(tb.home_ns(k), {bin("home-link"), "--patient", patient, "--pki", bundle, "--db",
                                       dir + "/" + name + ".db", "--hospital", Testbed::kHospitalIp,
                                       "--hospital-port", std::to_string(kPort)}),
                 dir + "/" + name + ".log", {{"CYCLONEDDS_URI", bus_config(dir + "/home-bus.xml", 0)}});
  }
};

// The monitor's JSON lines: the link state entries of the patient (node "link"), in order.
std::vector<std::string> link_states_seen(const std::string& monitor_log) {
  std::vector<std::string> out;
  std::istringstream in(read_file(monitor_log));
  std::string line;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.contains("health")) continue;
    for (const auto& h : j["health"])
      if (h.value("node", "") == "link") out.push_back(h.value("status", ""));
  }
  return out;
}

TEST(LinkNetns, three_homes_through_nat_lose_nothing_across_an_outage_and_a_hospital_restart) {
  if (const auto why = Testbed::unavailable(); !why.empty()) GTEST_SKIP() << why;
  TempDir dir;
  const std::string d = dir.path().string();
  Testbed tb(wan(d, 3));
  Site site(d, tb);
  run(bin("pki") + " init --dir " + site.pki);
  for (const char* p : kPatients) run(bin("pki") + " enroll --dir " + site.pki + " --patient " + p);
  run(bin("pki") + " enroll --dir " + site.pki +
      " --patient pat-EXPIRED-7734 --not-before 2026-01-01T00:00:00 --not-after 2026-01-02T00:00:00");
  run(bin("pki") + " init --dir " + d + "/rogue && " + bin("pki") + " enroll --dir " + d +
      "/rogue --patient " + kPatients[0]);
  run("cp -r " + site.pki + "/homes/" + kPatients[1] + " " + d + "/claims && cp " + site.pki + "/homes/" +
      kPatients[0] + "/link-id " + d + "/claims/");
  auto capture = start(
      "tcpdump",
      tb.in(tb.wan_ns(), {"/usr/bin/tcpdump", "-i", tb.wan_side(1), "-s", "0", "-U", "-w", d + "/wan1.pcap"}),
      d + "/tcpdump.log");
  site.start_hospital();
  site.start_monitor();
  ASSERT_TRUE(wait_until([&] { return !status(site.status_file).empty(); }, 60s))
      << read_file(site.hospital_log);
  // One port faces the WAN: Cyclone's own listener (7401) cannot be reached from a home.
  EXPECT_TRUE(reachable(tb.home_ns(1), Testbed::kHospitalIp, kPort));
  EXPECT_FALSE(reachable(tb.home_ns(1), Testbed::kHospitalIp, kPort + 1))
      << "Cyclone's own listener faces the WAN";

  auto home1 = site.home(1, 180), home2 = site.home(2, 180);
  std::vector<Process> refused;
  refused.push_back(site.link_only(2, "rogue", kPatients[0], d + "/rogue/homes/" + kPatients[0]));
  refused.push_back(site.link_only(2, "expired", "pat-EXPIRED-7734", site.pki + "/homes/pat-EXPIRED-7734"));
  refused.push_back(site.link_only(1, "claims", kPatients[0], d + "/claims"));
  ASSERT_TRUE(wait_until(
      [&] { return patient_status(site.status_file, kPatients[0]).value("live_arm", 0) > 100; }, 120s))
      << read_file(site.hospital_log);
  const std::int64_t t_live = wall_ns();
  std::this_thread::sleep_for(20s);
  refused.clear();  // stopped: they had 20 s to get anything in (a refusal takes ~1 s)

  // Home 1's uplink is cut for 60 s mid-session; recording goes on at home.
  const std::int64_t t_cut = wall_ns();
  tb.cut(1, true);
  std::this_thread::sleep_for(60s);
  tb.cut(1, false);
  const std::int64_t t_back = wall_ns();
  // Caught up when the hospital holds every row home 1 had recorded when its uplink came back.
  const std::string db1 = d + "/home1/home.db", session1 = wanemu::newest_session(db1, kPatients[0]);
  const std::int64_t rows_back = wanemu::session_rows(db1, kPatients[0], session1);
  const bool caught_up = wait_until(
      [&] { return wanemu::session_rows(site.hospital_db, kPatients[0], session1) >= rows_back; }, 90s);
  const double catch_up_s = static_cast<double>(wall_ns() - t_back) * 1e-9;
  std::printf("home 1 caught up %.1f s after its uplink came back\n", catch_up_s);
  EXPECT_TRUE(caught_up) << read_file(site.status_file);
  EXPECT_LT(catch_up_s, 45.0);  // target 30 s (armtrack-bench-link); a loaded CI machine gets more

  // The hospital is stopped once; a third home opens its session while it is down.
  const std::uint64_t epoch = status(site.status_file).value("epoch", std::uint64_t{0});
  const std::int64_t t_down = wall_ns();
  site.hospital->stop();
  auto home3 = site.home(3, 40);
  std::this_thread::sleep_for(20s);
  site.start_hospital();
  ASSERT_TRUE(
      wait_until([&] { return status(site.status_file).value("epoch", std::uint64_t{0}) != epoch; }, 60s));
  const std::int64_t t_up = wall_ns();

  for (auto* h : {&home1, &home2, &home3})
    EXPECT_EQ((*h)->wait(400s), 0) << (*h)->name() << "\n" << read_file(d + "/" + (*h)->name() + ".log");
  site.monitor->stop();
  capture->stop();
  // Every session of every home is at the hospital, identical stream by stream.
  for (int k = 1; k <= 3; ++k)
    expect_identical(d + "/home" + std::to_string(k) + "/home.db", site.hospital_db);

  // Live delay while the links were up (not during the cut, the restart, or the catch-up after them).
  for (int k = 0; k < 2; ++k) {
    auto v = wanemu::delays(site.delay_log, kPatients[k],
                            {{0, t_live},
                             {t_cut - 2'000'000'000, t_back + 15'000'000'000},
                             {t_down - 2'000'000'000, t_up + 15'000'000'000}});
    const double p50 = wanemu::percentile(v, 0.5), p99 = wanemu::percentile(v, 0.99);
    std::printf("home %d live delay over %zu samples: p50 %.1f ms, p99 %.1f ms\n", k + 1, v.size(), p50, p99);
    EXPECT_GT(v.size(), 500u);  // ~50 s of the links up at 25 Hz, fewer on a loaded machine
    EXPECT_LT(p50, 150.0);      // target 70 ms (armtrack-bench-link)
    EXPECT_LT(p99, 800.0);      // target 190 ms
  }
  // The monitor at the hospital showed home 1 offline, then back.
  const auto seen = link_states_seen(site.monitor_log);
  const auto offline = std::find_if(seen.begin(), seen.end(),
                                    [](const std::string& s) { return s.rfind("offline since", 0) == 0; });
  EXPECT_NE(offline, seen.end()) << "the monitor never showed home 1 offline";
  EXPECT_NE(
      std::find_if(offline, seen.end(), [](const std::string& s) { return s.rfind("connected", 0) == 0; }),
      seen.end())
      << "the monitor never showed home 1 back";
  // The refused homes, each said in the log of the side that refused it.
  const std::string hlog = read_file(site.hospital_log);
  const std::string rogue = run("openssl x509 -noout -subject -nameopt RFC2253 -in " + d + "/rogue/homes/" +
                                kPatients[0] + "/cert.pem");
  EXPECT_NE(hlog.find("refused participant " +
                      rogue.substr(rogue.find("CN="), rogue.find('\n') - rogue.find("CN="))),
            std::string::npos)
      << hlog;
  EXPECT_NE(read_file(d + "/expired.log").find("expired"), std::string::npos)
      << read_file(d + "/expired.log");
  EXPECT_NE(read_file(d + "/claims.log").find("do not allow"), std::string::npos)
      << read_file(d + "/claims.log");
  // Nothing readable on the WAN: no patient code, no session id, no sample value.
  const std::string pcap = d + "/wan1.pcap";
  EXPECT_GT(std::filesystem::file_size(pcap), 100000u);
  for (const char* p : kPatients) EXPECT_FALSE(wanemu::file_contains(pcap, p)) << p << " in clear on the WAN";
  store::Database home(d + "/home1/home.db", store::OpenOptions::watcher());
  const auto s = home.list_sessions().at(0);
  EXPECT_FALSE(wanemu::file_contains(pcap, s.meta.session_id)) << "the session id in clear on the WAN";
  const auto imu = home.imu(s.key);
  ASSERT_GT(imu.size(), 100u);
  // Nothing on the home's hot path waited for the WAN: the recorder received every IMU sample at
  // 100 Hz through the cut and the hospital's restart (a write blocked on the link, as DDS alone does
  // over TCP, would leave seconds without a receipt; a loaded machine, tens of milliseconds).
  EXPECT_GT(imu.size(), 17500u);
  std::int64_t gap = 0;
  for (std::size_t i = 1; i < imu.size(); ++i) gap = std::max(gap, imu[i].t_recv_ns - imu[i - 1].t_recv_ns);
  EXPECT_LT(gap, 1'000'000'000) << "the home's recorder received nothing for "
                                << static_cast<double>(gap) * 1e-6 << " ms";
  EXPECT_FALSE(wanemu::file_contains(pcap, bytes_of(imu[100].f_B[0]))) << "an IMU sample's value in clear";
  const auto arm = home.arm_states(home.track(s.key, "live")->id);
  ASSERT_GT(arm.size(), 100u);
  EXPECT_FALSE(wanemu::file_contains(pcap, bytes_of(arm[100].p_wrist_W[0])))
      << "an ArmState's value in clear";
  std::printf("uplink counters: %s\n", tb.stats().c_str());
}

}  // namespace
}  // namespace armtrack::link::testing
