// The link on one machine (loopback, no emulated WAN): armtrack home and armtrack hospital as a user
// runs them, with DDS Security and the guard. Runs everywhere; the netns test adds NAT and the WAN.
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <thread>

#include "io/test_dir.hpp"
#include "link_fixture.hpp"

namespace armtrack::link::testing {
namespace {
using namespace std::chrono_literals;
using io::testing::TempDir;

struct Hospital {
  std::string dir, pki, db, status, log, bus;
  int port = free_port(), dds_port = free_port();
  Process p;
  explicit Hospital(const std::string& d)
      : dir(d), pki(d + "/pki"), db(d + "/hospital.db"), status(d + "/status.json") {
    bus = bus_config(d + "/hospital-bus.xml", 150 + static_cast<int>(::getpid() % 50));
    log = d + "/hospital.log";
  }
  void start(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {bin("hospital"),
                                     "--pki",
                                     pki,
                                     "--db",
                                     db,
                                     "--port",
                                     std::to_string(port),
                                     "--dds-port",
                                     std::to_string(dds_port),
                                     "--status-file",
                                     status};
    args.insert(args.end(), extra.begin(), extra.end());
    p = testing::start("hospital", args, log, {{"CYCLONEDDS_URI", bus}});
  }
};

std::vector<std::string> home_link(const Hospital& h, const std::string& patient, const std::string& bundle,
                                   const std::string& db) {
  return {bin("home-link"),
          "--patient",
          patient,
          "--pki",
          bundle,
          "--db",
          db,
          "--hospital",
          "127.0.0.1",
          "--hospital-port",
          std::to_string(h.port),
          "--wan-interface",
          "lo"};
}

// `armtrack home` for patient P1 as the tests run it: one simulated circle session of `seconds`, on
// loopback, exiting once everything is at the hospital (or after `send_timeout` s). Its own bus (a
// domain of its own): ctest runs these tests side by side, and two homes of patient P1 on one
// domain would record each other's samples.
Process start_home(const Hospital& h, const std::string& d, int seconds, int send_timeout) {
  return start(
      "home",
      {bin("home"),
       "--patient",
       "P1",
       "--pki",
       h.pki + "/homes/P1",
       "--hospital",
       "127.0.0.1",
       "--hospital-port",
       std::to_string(h.port),
       "--wan-interface",
       "lo",
       "--db",
       d + "/home.db",
       "--logs",
       d + "/home-logs",
       "--simulate",
       "circle",
       "--sessions",
       "1",
       "--session-duration",
       std::to_string(seconds),
       "--exit-when-sent",
       "--send-timeout",
       std::to_string(send_timeout)},
      d + "/home.log",
      {{"CYCLONEDDS_URI", bus_config(d + "/home-bus.xml", 100 + static_cast<int>(::getpid() % 50))}});
}

TEST(LinkLoopback, copies_a_live_session_identically_across_a_hospital_crash) {
  TempDir dir;
  const std::string d = dir.path().string();
  Hospital h(d);
  run(bin("pki") + " init --dir " + h.pki);
  run(bin("pki") + " enroll --dir " + h.pki + " --patient P1");
  h.start();
  auto home = start_home(h, d, 20, 120);
  // Live first: ArmState reaches the hospital's status while the session runs.
  ASSERT_TRUE(wait_until([&] { return patient_status(h.status, "P1").value("live_arm", 0) > 50; }, 90s))
      << read_file(h.log) << read_file(d + "/home.log");
  // The hospital dies mid-session (no clean stop) and comes back: its store resumes from its disk.
  h.p->signal(SIGKILL);
  h.p->wait(10s);
  std::this_thread::sleep_for(3s);
  h.start();
  ASSERT_EQ(home->wait(200s), 0) << read_file(d + "/home.log") << read_file(h.log);
  expect_identical(d + "/home.db", h.db);
  // Cyclone 0.10.2 leaves Nagle's algorithm on for its connection to the hospital; the home's link
  // found that connection among its sockets and turned it off (link/tcp_nodelay.hpp). Should a later
  // Cyclone set TCP_NODELAY itself, this line is no longer written, and the workaround can go.
  const std::string link_log = read_file(d + "/home-logs/home-link.log");
  EXPECT_NE(link_log.find("TCP_NODELAY set on the connection to the hospital"), std::string::npos)
      << link_log;
  const std::string list = run(bin("sessions") + " list --db " + h.db);
  EXPECT_NE(list.find("complete"), std::string::npos) << list;
  EXPECT_NE(run(bin("sessions") + " list --db " + d + "/home.db").find("at the hospital"), std::string::npos);
}

// The per-patient limit as wired into the hospital: it tells each home its backfill limit in its
// heartbeat and drops what is over it unacknowledged (to be sent again); a home paces its backfill
// to 90 % of it, so that nothing is lost to the limit, and the session arrives identical.
TEST(LinkLoopback, a_home_under_a_backfill_limit_paces_to_it_and_loses_nothing) {
  TempDir dir;
  const std::string d = dir.path().string();
  Hospital h(d);
  run(bin("pki") + " init --dir " + h.pki);
  run(bin("pki") + " enroll --dir " + h.pki + " --patient P1");
  // A running session's rows need about 260 kbit/s (every track, compressed): 160 is below it.
  h.start({"--max-kbit-per-patient", "160"});
  const auto t0 = std::chrono::steady_clock::now();
  auto home = start_home(h, d, 12, 240);
  ASSERT_EQ(home->wait(300s), 0) << read_file(d + "/home.log") << read_file(h.log);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  expect_identical(d + "/home.db", h.db);
  const std::string log = read_file(h.log);
  EXPECT_EQ(log.find("sends faster than its limit"), std::string::npos) << log;
  std::printf("# backfill limit 160 kbit/s: a 12 s session arrived whole %.0f s after the home started\n",
              took);
}

TEST(LinkLoopback, refuses_other_cas_expired_permissions_other_partitions_and_other_patients_data) {
  TempDir dir;
  const std::string d = dir.path().string();
  Hospital h(d);
  run(bin("pki") + " init --dir " + h.pki);
  for (const char* p : {"P1", "P2"}) run(bin("pki") + " enroll --dir " + h.pki + " --patient " + p);
  run(bin("pki") + " enroll --dir " + h.pki +
      " --patient P3 --not-before 2026-01-01T00:00:00 --not-after 2026-01-02T00:00:00");
  run(bin("pki") + " init --dir " + d + "/rogue");  // a look-alike: the same names, other keys
  run(bin("pki") + " enroll --dir " + d + "/rogue --patient P1");
  // An enrolled home (P2) that claims P1's partition on the WAN.
  run("cp -r " + h.pki + "/homes/P2 " + d + "/claims-P1 && cp " + h.pki + "/homes/P1/link-id " + d +
      "/claims-P1/");
  h.start();
  ASSERT_TRUE(wait_until([&] { return !status(h.status).empty(); }, 30s)) << read_file(h.log);
  std::vector<Process> homes;
  homes.push_back(start("rogue", home_link(h, "P1", d + "/rogue/homes/P1", d + "/a.db"), d + "/rogue.log"));
  homes.push_back(start("expired", home_link(h, "P3", h.pki + "/homes/P3", d + "/b.db"), d + "/expired.log"));
  homes.push_back(start("claims", home_link(h, "P1", d + "/claims-P1", d + "/c.db"), d + "/claims.log"));
  // P2's own partition, but data naming P1 (its live NodeHealth): the hospital refuses what it reads.
  homes.push_back(start("names", home_link(h, "P1", h.pki + "/homes/P2", d + "/e.db"), d + "/names.log"));
  const std::string rogue =
      run("cat " + d + "/rogue/homes/P1/cert.pem | openssl x509 -noout -subject -nameopt RFC2253");
  const std::string rogue_subject = rogue.substr(rogue.find("CN="), rogue.find('\n') - rogue.find("CN="));
  EXPECT_TRUE(wait_until(
      [&] {
        const std::string log = read_file(h.log);
        return log.find("refused participant " + rogue_subject) != std::string::npos &&
               log.find("that names patient P1") != std::string::npos;
      },
      60s))
      << read_file(h.log);
  const std::string log = read_file(h.log);
  EXPECT_NE(log.find("not signed by the identity CA"), std::string::npos) << log;
  EXPECT_NE(log.find("a home may only send its own patient's data"), std::string::npos) << log;
  EXPECT_TRUE(
      wait_until([&] { return read_file(d + "/expired.log").find("expired") != std::string::npos; }, 20s))
      << read_file(d + "/expired.log");
  EXPECT_NE(read_file(d + "/expired.log").find("2026-01-02T00:00:00"), std::string::npos);
  EXPECT_TRUE(
      wait_until([&] { return read_file(d + "/claims.log").find("do not allow") != std::string::npos; }, 20s))
      << read_file(d + "/claims.log");
  // None of them got anything into the hospital's store.
  EXPECT_EQ(run(bin("sessions") + " list --db " + h.db).find("P1 "), std::string::npos);
}

// A TCP connection to 127.0.0.1:port that has sent `bytes` (closed by the destructor).
struct Sender {
  int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  Sender(int port, const std::string& bytes) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 && !bytes.empty())
      (void)!::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
  }
  ~Sender() { ::close(fd); }
  bool send_byte() { return ::send(fd, "\0", 1, MSG_NOSIGNAL) == 1; }
};

// Measured (README, "Home to hospital"): Cyclone's own plain TCP listener survives garbage, but a
// sender that begins a message and then sends a byte a second holds its one receive thread, and the
// hospital hears no home for as long as it likes. The guard in front of it must keep the home heard.
TEST(LinkLoopback, garbage_and_a_slow_sender_at_the_guard_do_not_silence_a_home) {
  TempDir dir;
  const std::string d = dir.path().string();
  Hospital h(d);
  run(bin("pki") + " init --dir " + h.pki);
  run(bin("pki") + " enroll --dir " + h.pki + " --patient P1");
  h.start();
  auto home = start("home-link", home_link(h, "P1", h.pki + "/homes/P1", d + "/home.db"), d + "/home.log");
  ASSERT_TRUE(
      wait_until([&] { return patient_status(h.status, "P1").value("state", "") == "connected"; }, 60s))
      << read_file(h.log) << read_file(d + "/home.log");
  std::mt19937 rng(7);
  std::string noise(4096, '\0');
  for (auto& c : noise) c = static_cast<char>(rng());
  for (const std::string& junk :
       {noise, std::string("\x16\x03\x01\x00\xc8\x01\x00\x00\xc4\x03\x03", 11) + noise,
        std::string("GET / HTTP/1.1\r\nHost: x\r\n\r\n"), std::string()})
    for (int i = 0; i < 10; ++i) Sender(h.port, junk);
  // Part of a DDS message as Cyclone frames it (a 200-byte message announced), then a byte a second.
  std::string part =
      std::string("RTPS\x02\x01\x01\x10", 8) + std::string(12, '\xab') + std::string("\x81\x01\x04\x00", 4);
  part += std::string("\xc8\x00\x00\x00", 4);
  Sender slow(h.port, part);
  double worst_s = 0.0;
  for (int i = 0; i < 10 && slow.send_byte(); ++i) {
    std::this_thread::sleep_for(1s);
    const auto j = status(h.status);
    const auto p = patient_status(h.status, "P1");
    worst_s = std::max(worst_s, static_cast<double>(j.value("t_ns", std::int64_t{0}) -
                                                    p.value("last_heard_ns", std::int64_t{0})) *
                                    1e-9);
  }
  std::printf("the home unheard at most %.1f s while a slow sender was at the guard\n", worst_s);
  EXPECT_LT(worst_s, 3.0);
  EXPECT_TRUE(h.p->running()) << read_file(h.log);
  EXPECT_EQ(patient_status(h.status, "P1").value("state", ""), "connected");
  const std::string log = read_file(h.log);
  EXPECT_NE(log.find("guard: closed the connection from 127.0.0.1"), std::string::npos) << log;
}

}  // namespace
}  // namespace armtrack::link::testing
