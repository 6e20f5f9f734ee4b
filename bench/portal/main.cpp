// armtrack-bench-portal: the clinician portal's figures beside the targets of issue #15. The HTTPS
// server runs in this process on loopback (port 0); the browser figures come from
// bench/portal/browser.mjs (Debian's chromium, playwright-core). Exits 1 when a target is missed.
//   Argon2id verify 20-500 ms; login p95 <= 400 ms; lockout as specified under a bounded loop;
//   TLS 1.1 refused, 1.2 and 1.3 spoken; 9 KiB header -> 431, 2 MiB body -> 413, one byte every
//   5 s dropped within 10 s; with 100 live streams open the patients page p95 <= 100 ms;
//   (browser) DDS -> drawn p50 <= 20 ms, p99 <= 100 ms, angle to 0.1 deg, resume <= 2 s with no
//   missing sequence number; 50 patients / 10,000 sessions pages <= 1 s; replay seek <= 300 ms;
//   axe-core: no serious or critical violation.
#include <poll.h>
#include <armtrack/dds/clock.hpp>
#include <armtrack/live/process.hpp>
#include <armtrack/portal/server.hpp>
#include <armtrack/portal/tls.hpp>
#include <armtrack/store/database.hpp>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <regex>
#include <thread>

#include "https_client.hpp"

using namespace armtrack;
using namespace armtrack::portal;
using testing::status_of;
using testing::TlsConnection;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {

constexpr const char* kPassword = "violet tram ladder";
bool all_met = true;

void verdict(bool ok, const char* what) {
  std::printf("  %-70s %s\n", what, ok ? "met" : "MISSED");
  all_met = all_met && ok;
}

double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }
double pct(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}
std::string grab(const std::string& text, const std::string& pattern) {
  std::smatch m;
  return std::regex_search(text, m, std::regex(pattern)) ? std::string(m[1]) : "";
}

/// A signed-in client: cookie and CSRF token, over one keep-alive connection.
struct Signed {
  std::string cookie;
  std::string csrf;
};

std::string post_login(TlsConnection& c, int port, const std::string& name, const std::string& pw,
                       std::string* login_cookie) {
  c.write("GET /login HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n\r\n");
  const auto page = c.read();
  *login_cookie = grab(page, "Set-Cookie: __Host-armtrack-login=([^;]+)");
  const auto token = grab(page, "name=\"csrf\" value=\"([^\"]+)\"");
  const std::string body = "name=" + name + "&password=" + pw + "&csrf=" + token;
  return "POST /login HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
         "\r\nOrigin: https://127.0.0.1:" + std::to_string(port) +
         "\r\nCookie: __Host-armtrack-login=" + *login_cookie +
         "\r\nContent-Type: application/x-www-form-urlencoded\r\nContent-Length: " +
         std::to_string(body.size()) + "\r\n\r\n" + body;
}

Signed sign_in(int port, const std::string& name) {
  TlsConnection c(port);
  std::string lc;
  c.write(post_login(c, port, name, "violet+tram+ladder", &lc));
  const auto r = c.read();
  return {grab(r, "Set-Cookie: __Host-armtrack=([^;]+)"), ""};
}

void argon2_figures() {
  const auto phc = hash_password(kPassword);
  std::vector<double> t;
  for (int i = 0; i < 15; ++i) {
    const auto t0 = Clock::now();
    verify_password(phc, kPassword);
    t.push_back(ms(Clock::now() - t0));
  }
  std::printf("Argon2id (m=19 MiB, t=2, p=1) verify: median %.1f ms, min %.1f, max %.1f (15 runs)\n",
              pct(t, 0.5), *std::min_element(t.begin(), t.end()), *std::max_element(t.begin(), t.end()));
  verdict(pct(t, 0.5) >= 20 && pct(t, 0.5) <= 500, "one Argon2id verify 20-500 ms");
}

void login_figures(int port) {
  std::vector<double> t;
  for (int i = 0; i < 25; ++i) {
    TlsConnection c(port);
    std::string lc;
    const auto req = post_login(c, port, "bench", "violet+tram+ladder", &lc);
    const auto t0 = Clock::now();
    c.write(req);
    const auto r = c.read();
    t.push_back(ms(Clock::now() - t0));
    if (status_of(r) != 303) std::printf("  login %d answered %d\n", i, status_of(r));
  }
  std::printf(
      "login (POST /login over HTTPS, Argon2id verify + session): p50 %.1f ms, p95 %.1f ms (25 logins)\n",
      pct(t, 0.5), pct(t, 0.95));
  verdict(pct(t, 0.95) <= 400, "login p95 <= 400 ms");
}

void lockout_figures(int port) {
  std::vector<int> statuses;
  int evaluated = 0, before_first_wait = -1;
  bool locked = false;
  const auto t0 = Clock::now();
  for (int i = 0; i < 40 && Clock::now() - t0 < 90s && !locked; ++i) {
    TlsConnection c(port);
    std::string lc;
    c.write(post_login(c, port, "victim", "wrong+password+" + std::to_string(i), &lc));
    const auto r = c.read();
    const int st = status_of(r);
    if (st == 401) ++evaluated;
    if (st == 429) {
      if (before_first_wait < 0) before_first_wait = evaluated;
      locked = r.find("locked") != std::string::npos;
      const auto after = grab(r, "Retry-After: (\\d+)");
      if (!locked && !after.empty()) std::this_thread::sleep_for(std::chrono::seconds(std::stoi(after)));
    }
  }
  std::printf(
      "lockout loop (<= 40 attempts, <= 90 s): %d evaluated failures, the first wait after %d, locked: %s, "
      "in %.1f s\n",
      evaluated, before_first_wait, locked ? "yes" : "no", ms(Clock::now() - t0) / 1000);
  verdict(before_first_wait == 5 && evaluated == 10 && locked,
          "growing delay after 5 failures, lock after 10");
}

void tls_figures(int port) {
  auto client = [&](const std::string& flags) {
    int rc = 0;
    const auto cmd = "echo | timeout 20 openssl s_client -connect 127.0.0.1:" + std::to_string(port) + " " +
                     flags + " 2>&1";
    FILE* p = ::popen(cmd.c_str(), "r");
    std::string text;
    char buf[4096];
    while (p && std::fgets(buf, sizeof buf, p)) text += buf;
    rc = p ? ::pclose(p) : -1;
    return std::make_pair(rc == 0, text);
  };
  const auto v13 = client("-tls1_3"), v12 = client("-tls1_2"),
             v11 = client("-tls1_1 -cipher DEFAULT@SECLEVEL=0");
  const bool ok13 = v13.first && v13.second.find("TLSv1.3") != std::string::npos;
  const bool ok12 = v12.first && v12.second.find("TLSv1.2") != std::string::npos;
  const bool refused11 = !v11.first && v11.second.find("alert protocol version") != std::string::npos;
  std::printf("TLS: 1.3 %s, 1.2 %s, 1.1 %s\n", ok13 ? "spoken" : "FAILED", ok12 ? "spoken" : "FAILED",
              refused11 ? "refused (protocol version alert)" : "NOT REFUSED");
  verdict(ok13 && ok12 && refused11, "openssl s_client -tls1_1 fails; 1.2 and 1.3 succeed");
}

void limit_figures(int port) {
  TlsConnection a(port);
  a.write("GET /login HTTP/1.1\r\nHost: x\r\nX-Pad: " + std::string(9 * 1024, 'a') + "\r\n\r\n");
  const int s431 = status_of(a.read());
  TlsConnection b(port);
  b.write(
      "POST /login HTTP/1.1\r\nHost: x\r\nContent-Type: "
      "application/x-www-form-urlencoded\r\nContent-Length: " +
      std::to_string(2 * 1024 * 1024) + "\r\n\r\n" + std::string(65536, 'a'));
  const int s413 = status_of(b.read());
  TlsConnection c(port);
  const std::string req = "GET /login HTTP/1.1\r\nHost: x\r\n\r\n";
  const auto t0 = Clock::now();
  for (std::size_t i = 0; i < req.size() && !c.closed() && Clock::now() - t0 < 20s; ++i) {
    if (!c.write(req.substr(i, 1))) break;
    c.wait_closed(5s);
  }
  const double dropped = c.closed() ? ms(Clock::now() - t0) / 1000 : -1;
  std::printf("limits: 9 KiB header -> %d, 2 MiB body -> %d, one byte every 5 s dropped after %.1f s\n", s431,
              s413, dropped);
  verdict(s431 == 431 && s413 == 413 && dropped > 0 && dropped <= 10,
          "431 / 413 / slow client dropped within 10 s");
}

void streams_figures(int port, LiveHub& hub, const Signed& who) {
  std::atomic<bool> feeding{true};
  std::thread feeder([&] {  // 10 patients at 100 Hz, as ten fusion nodes would
    std::uint64_t seq = 0;
    auto next = Clock::now();
    while (feeding) {
      ++seq;
      for (int p = 0; p < 10; ++p) {
        LiveSample s;
        s.patient = "P" + std::to_string(p);
        s.session = "SES";
        s.seq = seq;
        s.t_meas_ns = s.t_recv_ns = dds::now_ns();
        s.flexion_deg = 40;
        hub.on_sample(s);
      }
      next += 10ms;
      std::this_thread::sleep_until(next);
    }
  });
  std::vector<std::unique_ptr<TlsConnection>> streams;
  for (int i = 0; i < 100; ++i) {
    streams.push_back(std::make_unique<TlsConnection>(port));
    streams.back()->write("GET /patients/P" + std::to_string(i % 10) +
                          "/live/events HTTP/1.1\r\nHost: x\r\nCookie: "
                          "__Host-armtrack=" +
                          who.cookie + "\r\nAccept: text/event-stream\r\n\r\n");
  }
  std::atomic<bool> draining{true};
  std::atomic<std::uint64_t> bytes{0};
  std::thread drain([&] {
    while (draining)
      for (auto& s : streams) bytes += s->read(1ms).size();
  });
  std::this_thread::sleep_for(2s);
  TlsConnection page(port);
  std::vector<double> t;
  int ok = 0;
  for (int i = 0; i < 100; ++i) {
    const auto t0 = Clock::now();
    page.write("GET /patients HTTP/1.1\r\nHost: x\r\nCookie: __Host-armtrack=" + who.cookie + "\r\n\r\n");
    ok += status_of(page.read()) == 200;
    t.push_back(ms(Clock::now() - t0));
  }
  const auto b0 = bytes.load();
  std::this_thread::sleep_for(1s);
  const double rate_kb = static_cast<double>(bytes.load() - b0) / 1024;
  draining = false;
  drain.join();
  feeding = false;
  feeder.join();
  std::printf(
      "with 100 live streams open (10 patients x 100 Hz, %.0f KiB/s to them): GET /patients p50 %.1f ms, p95 "
      "%.1f ms (%d of 100 answered 200)\n",
      rate_kb, pct(t, 0.5), pct(t, 0.95), ok);
  verdict(ok == 100 && pct(t, 0.95) <= 100, "patients page p95 <= 100 ms with 100 live streams");
}

int browser_figures() {
  const std::string script = std::string(ARMTRACK_SOURCE_DIR) + "/bench/portal/browser.mjs";
  const std::string cmd = "ARMTRACK_BIN_DIR=" + live::self_dir() +
                          " ARMTRACK_SOURCE_DIR=" + ARMTRACK_SOURCE_DIR + " node " + script;
  FILE* p = ::popen(cmd.c_str(), "r");
  char buf[4096];
  int missed = 0;
  while (p && std::fgets(buf, sizeof buf, p)) {
    std::fputs(buf, stdout);
    if (std::strstr(buf, "MISSED")) ++missed;
  }
  const int rc = p ? ::pclose(p) : -1;
  if (rc != 0 && missed == 0) {
    std::printf("  the browser benchmark failed (exit %d)\n", rc);
    return 1;
  }
  return missed;
}

}  // namespace

int main(int argc, char** argv) {
  const bool browser = !(argc > 1 && std::string(argv[1]) == "--no-browser");
  live::default_to_loopback_config();
  char tmpl[] = "/tmp/armtrack-bench-portal-XXXXXX";
  const std::filesystem::path dir = ::mkdtemp(tmpl);
  { store::Database create(dir / "store.db"); }
  auto index = open_index((dir / "index.db").string());
  StoreAccess store(dir / "store.db", dir / "cache");
  LiveHub hub;
  AppOptions ao;
  ao.assets = dir;
  App app(*index, store, &hub, ao);
  const auto t = dds::now_ns();
  const auto bench =
      index->add_account({0, "bench", Role::kClinician, hash_password(kPassword), false, t, t});
  index->add_account({0, "victim", Role::kClinician, hash_password(kPassword), false, t, t});
  for (int p = 0; p < 10; ++p) {
    const auto code = "P" + std::to_string(p);
    index->ensure_patient(code, t);
    index->assign(bench, code);
  }
  make_self_signed(dir / "cert.pem", dir / "key.pem");
  ServerOptions so;
  so.port = 0;
  so.certificate = dir / "cert.pem";
  so.private_key = dir / "key.pem";
  Server server(app, so);
  server.start();
  const int port = server.port();
  std::printf("armtrack-bench-portal: HTTPS on 127.0.0.1:%d, index %s\n", port, index->describe().c_str());
  argon2_figures();
  login_figures(port);
  tls_figures(port);
  limit_figures(port);
  streams_figures(port, hub, sign_in(port, "bench"));
  lockout_figures(port);
  server.stop();
  int missed = 0;
  if (browser) missed = browser_figures();
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  const bool ok = all_met && missed == 0;
  std::printf("%s\n", ok ? "every target met" : "some target MISSED");
  return ok ? 0 : 1;
}
