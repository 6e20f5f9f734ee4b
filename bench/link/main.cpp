// armtrack-bench-link: the home-to-hospital link's figures (issue #14's targets) over a small internet
// in network namespaces (tools/wanemu/testbed.hpp): each home behind its own NAT router, its uplink
// emulated in user space (this kernel has no tc netem) with 40 +- 10 ms one way, 2 % loss, 2 Mbit/s.
//  1. Live: home 1 with DDS Security into the hospital, home 2 without into a second, plain hospital
//     beside it, in the same run: live delay (measurement time -> hospital receipt) p50 / p99 of each,
//     the difference being the cost of security on the live hop; bytes per second per patient on the
//     uplink while live.
//  2. Outage: home 1's uplink cut for --outage s mid-session; the time from the link's return until the
//     hospital holds every row the home had then (catch-up), the uplink's rate meanwhile.
//  3. Backfill: a --backfill-min minute session recorded while offline (armtrack sim, imported into
//     home 3's store), then sent by armtrack home-link: time to complete, rows and bits per second.
//  Every session compared at the end with the home's, stream by stream (rows, checksums): loss.
//  --homes N --home-namespaces M instead runs the fleet (fleet.cpp): N real homes behind M NATs into one
//  hospital, deadline misses and loss per patient, the hospital's CPU per patient.
// Needs root (network namespaces). Exits 1 when a target is missed, 2 when it cannot run.
#include <armtrack/live/options.hpp>
#include <armtrack/store/database.hpp>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "fleet.hpp"
#include "scenario.hpp"

using namespace armtrack;
using namespace std::chrono_literals;
namespace fs = std::filesystem;
using bench_link::must;
using bench_link::since_s;
using bench_link::wall_ns;
using wanemu::bin;

namespace {

struct BenchOptions {
  double session = 150.0;      // s of each live session
  double outage = 60.0;        // s home 1's uplink is cut
  double backfill_min = 30.0;  // minutes of the session sent by backfill
  double trickle = 1.0;        // s: armtrack home --trickle
  double delay_ms = 40.0, jitter_ms = 10.0, loss = 0.02, uplink_kbit = 2000.0;
  bench_link::FleetOptions fleet{0};  // --homes N: the fleet part instead of the parts above
  std::string keep;                   // folder kept with the stores and logs ("": a temporary one, removed)
};

const char* const kSecure = "pat-bench-1";
const char* const kPlain = "pat-bench-2";
const char* const kBackfill = "pat-bench-3";

// Bytes home k's uplink has carried so far (home -> hospital).
double uplink_bytes(wanemu::Testbed& tb, int k) {
  const auto j = nlohmann::json::parse(tb.stats(), nullptr, false);
  const std::string name = "home" + std::to_string(k);
  return j.is_object() && j.contains(name) ? j[name]["a_to_b"].value("bytes", 0.0) : NAN;
}

struct Bench {
  BenchOptions o;
  std::string d;
  wanemu::Testbed& tb;
  std::vector<bool> met;

  void verdict(const char* what, bool ok) {
    met.push_back(ok);
    std::printf("  %-58s %s\n", what, ok ? "met" : "MISSED");
  }
  wanemu::Process hospital(const std::string& name, int port, const std::string& patients, bool secure) {
    std::vector<std::string> argv = {bin("hospital"),
                                     "--pki",
                                     d + "/pki",
                                     "--patients",
                                     patients,
                                     "--db",
                                     d + "/" + name + ".db",
                                     "--port",
                                     std::to_string(port),
                                     "--dds-port",
                                     std::to_string(port + 1),
                                     "--status-file",
                                     d + "/" + name + ".json",
                                     "--delay-log",
                                     d + "/" + name + "-delays.csv"};
    if (!secure) argv.insert(argv.end(), {"--no-security", "--wan-domain", "78"});
    return wanemu::start(
        name, tb.in(tb.hospital_ns(), argv), d + "/" + name + ".log",
        {{"CYCLONEDDS_URI", wanemu::bus_config(d + "/" + name + "-bus.xml", secure ? 0 : 1)}});
  }
  wanemu::Process home(int k, const char* patient, int port, bool secure) {
    const std::string h = d + "/home" + std::to_string(k);
    auto argv = wanemu::home_command(patient, d + "/pki/homes/" + patient, port, h, o.session, k, 600);
    argv.insert(argv.end(), {"--trickle", std::to_string(o.trickle)});
    if (!secure) argv.insert(argv.end(), {"--no-security", "--wan-domain", "78"});
    return wanemu::start("home" + std::to_string(k), tb.in(tb.home_ns(k), argv), h + ".log",
                         {{"CYCLONEDDS_URI", wanemu::bus_config(h + "-bus.xml", 0)}});
  }
  bool live_at(const std::string& status, const char* patient) {
    return wanemu::patient_status(status, patient).value("live_arm", 0) > 100;
  }
  void print_delays(const char* label, const std::string& log, const char* patient,
                    const std::vector<std::pair<std::int64_t, std::int64_t>>& excluded, double* p50_out) {
    const auto v = wanemu::delays(log, patient, excluded);
    const double p50 = wanemu::percentile(v, 0.5), p99 = wanemu::percentile(v, 0.99);
    std::printf("live delay %-18s %6zu ArmStates: p50 %6.1f ms  p99 %6.1f ms\n", label, v.size(), p50, p99);
    if (p50_out) *p50_out = p50;
  }

  void run() {
    must(bin("pki") + " init --dir " + d + "/pki > /dev/null");
    for (const char* p : {kSecure, kPlain, kBackfill})
      must(bin("pki") + " enroll --dir " + d + "/pki --patient " + p + " > /dev/null");
    auto secure_h = hospital("hospital", 7400, std::string(kSecure) + "," + kBackfill, true);
    auto plain_h = hospital("plain-hospital", 7500, kPlain, false);
    const std::int64_t t_start = wall_ns();
    auto home1 = home(1, kSecure, 7400, true), home2 = home(2, kPlain, 7500, false);
    const std::string st = d + "/hospital.json", plain_st = d + "/plain-hospital.json";
    if (!wanemu::wait_until([&] { return live_at(st, kSecure) && live_at(plain_st, kPlain); }, 120s))
      throw std::runtime_error("the homes' live streams did not reach the hospitals within 120 s (logs in " +
                               d + ")");
    std::printf("first live samples at the hospitals %.1f s after the homes started\n", since_s(t_start));

    // 1. Live bandwidth per patient, 30 s of the session running.
    const double b1 = uplink_bytes(tb, 1), b2 = uplink_bytes(tb, 2);
    auto payload = [&] { return wanemu::patient_status(st, kSecure).value("batch_payload_bytes", 0.0); };
    const double p1 = payload();
    const std::int64_t t_live = wall_ns();
    std::this_thread::sleep_for(30s);
    const double live_s = since_s(t_live);
    const double live1 = (uplink_bytes(tb, 1) - b1) * 8 / live_s / 1000,
                 live2 = (uplink_bytes(tb, 2) - b2) * 8 / live_s / 1000;
    std::printf("uplink while live: %.1f kbit/s per patient with DDS Security, %.1f kbit/s without\n", live1,
                live2);
    std::printf("  of which the session's rows as recorded (compressed batches, payload only): %.1f kbit/s\n",
                (payload() - p1) * 8 / live_s / 1000);

    // 2. Outage and catch-up.
    const std::int64_t t_cut = wall_ns();
    tb.cut(1, true);
    std::this_thread::sleep_for(std::chrono::duration<double>(o.outage));
    const std::string db1 = d + "/home1/home.db", s1 = wanemu::newest_session(db1, kSecure);
    tb.cut(1, false);
    const std::int64_t t_back = wall_ns();
    const std::int64_t rows_back = wanemu::session_rows(db1, kSecure, s1);
    const double bytes_back = uplink_bytes(tb, 1);
    const bool caught = wanemu::wait_until(
        [&] { return wanemu::session_rows(d + "/hospital.db", kSecure, s1) >= rows_back; }, 300s);
    const double catch_s = since_s(t_back);
    const double catch_kbit = (uplink_bytes(tb, 1) - bytes_back) * 8 / catch_s / 1000;
    std::printf(
        "outage of %.0f s: caught up %.1f s after the link returned (%lld rows), uplink %.1f kbit/s "
        "meanwhile%s\n",
        o.outage, catch_s, static_cast<long long>(rows_back), catch_kbit, caught ? "" : " (NOT caught up)");

    // Re-matching: the first live ArmState the hospital received after the link returned.
    std::int64_t t_relive = 0;
    {
      std::ifstream in(d + "/hospital-delays.csv");
      std::string line;
      while (!t_relive && std::getline(in, line))
        if (line.find(kSecure) != std::string::npos && std::isdigit(static_cast<unsigned char>(line[0])) &&
            std::stoll(line) > t_back)
          t_relive = std::stoll(line);
    }
    std::printf(
        "live again at the hospital %.1f s after the link returned (DDS re-matched or the watchdog's "
        "restart)\n",
        t_relive ? static_cast<double>(t_relive - t_back) * 1e-9 : NAN);
    const int rc1 = home1->wait(900s), rc2 = home2->wait(900s);
    const double session_wall = since_s(t_start);
    // 3. Backfill of a long session recorded while offline.
    const double backfill = backfill_phase();
    const double cpu = secure_h->cpu_seconds();
    const double hospital_wall = since_s(t_start);
    secure_h->stop();
    plain_h->stop();

    std::printf("\n");
    double p50_secure = NAN, p50_plain = NAN;
    print_delays("with DDS Security", d + "/hospital-delays.csv", kSecure,
                 {{0, t_live},
                  {t_cut - 2'000'000'000, t_back + static_cast<std::int64_t>(catch_s * 1e9) + 5'000'000'000}},
                 &p50_secure);
    print_delays("plain DDS", d + "/plain-hospital-delays.csv", kPlain, {{0, t_live}}, &p50_plain);
    std::printf("cost of DDS Security on the live hop: p50 %+.1f ms\n", p50_secure - p50_plain);
    std::printf("hospital CPU: %.1f %% of a core over %.0f s for 2 patients (%.2f %% per patient)\n",
                100 * cpu / hospital_wall, hospital_wall, 50 * cpu / hospital_wall);
    std::size_t lost = 0;
    for (const auto& [db, hdb] : {std::pair{db1, d + "/hospital.db"},
                                  {d + "/home2/home.db", d + "/plain-hospital.db"},
                                  {d + "/home3.db", d + "/hospital.db"}})
      for (const auto& diff : wanemu::differences(db, hdb)) std::printf("  LOSS %s\n", diff.c_str()), ++lost;
    std::printf("sessions compared with the homes' (rows and checksum per stream): %s\n",
                lost ? "DIFFER" : "identical");
    std::printf("homes: exit %d and %d (0: every session at the hospital), %.0f s\n\n", rc1, rc2,
                session_wall);

    std::printf("targets:\n");
    verdict("live delay p50 <= emulated delay + 30 ms", p50_secure <= o.delay_ms + 30);
    const double p99 = wanemu::percentile(wanemu::delays(d + "/hospital-delays.csv", kSecure,
                                                         {{0, t_live}, {t_cut - 2'000'000'000, wall_ns()}}),
                                          0.99);
    verdict("live delay p99 <= emulated delay + 150 ms (before the outage)", p99 <= o.delay_ms + 150);
    verdict("live session fits a 1 Mbit/s uplink, half of it spare (<= 500 kbit/s)", live1 <= 500);
    verdict("catch-up after the outage <= 30 s", caught && catch_s <= 30);
    verdict("30-minute session's backfill on 2 Mbit/s <= 10 min", backfill * 30 / o.backfill_min <= 600);
    verdict("zero samples lost", lost == 0 && rc1 == 0 && rc2 == 0);
  }

  // Returns the seconds the backfill took (infinite when it did not finish).
  double backfill_phase() {
    const std::string sim = d + "/backfill-sim", db = d + "/home3.db";
    must(bin("sim") + " --pattern reach --duration " + std::to_string(o.backfill_min * 60) + " -o " + sim +
         " > " + d + "/sim.log 2>&1");
    must(bin("sessions") + " import " + sim + " --patient " + kBackfill + " --db " + db + " > " + d +
         "/import.log 2>&1");
    store::Database home(db, store::OpenOptions::watcher());
    const auto s = home.list_sessions().at(0);
    std::int64_t rows = 0;
    for (const auto& t : home.topic_stats(s.key)) rows += t.count;
    const double bytes0 = uplink_bytes(tb, 3);
    const std::int64_t t0 = wall_ns();
    auto link = wanemu::start("home3-link",
                              tb.in(tb.home_ns(3), {bin("home-link"), "--patient", kBackfill, "--pki",
                                                    d + "/pki/homes/" + kBackfill, "--db", db, "--hospital",
                                                    wanemu::Testbed::kHospitalIp, "--hospital-port", "7400"}),
                              d + "/home3-link.log",
                              {{"CYCLONEDDS_URI", wanemu::bus_config(d + "/home3-bus.xml", 0)}});
    const bool done = wanemu::wait_until(
        [&] { return wanemu::session_rows(d + "/hospital.db", kBackfill, s.meta.session_id) >= rows; }, 900s);
    const double secs = since_s(t0), bytes = uplink_bytes(tb, 3) - bytes0;
    std::printf(
        "backfill of a %.0f-minute session (%lld rows, %.1f MB on the uplink): %.1f s, %.0f rows/s, %.1f "
        "kbit/s%s\n",
        o.backfill_min, static_cast<long long>(rows), bytes / 1e6, secs, static_cast<double>(rows) / secs,
        bytes * 8 / secs / 1000, done ? "" : " (NOT finished)");
    std::printf("  %.0f bytes per row on the wire; a 30-minute session at this rate: %.0f s\n",
                bytes / static_cast<double>(rows), secs * 30 / o.backfill_min);
    wanemu::wait_until([&] { return wanemu::differences(db, d + "/hospital.db").empty(); }, 30s);
    link->stop();
    return done ? secs : INFINITY;
  }
};

}  // namespace

int main(int argc, char** argv) {
  BenchOptions o;
  live::Options opts(
      "armtrack-bench-link",
      "The home-to-hospital link over an emulated WAN in network namespaces: delay, bandwidth, "
      "catch-up, backfill (needs root).");
  opts.add("session", o.session, "seconds of each live session");
  opts.add("outage", o.outage, "seconds home 1's uplink is cut mid-session");
  opts.add("backfill-min", o.backfill_min, "minutes of the session sent by backfill");
  opts.add("trickle", o.trickle, "s: a running session's rows go to the hospital this often (armtrack home)");
  opts.add("delay", o.delay_ms, "ms: one-way delay of the emulated WAN");
  opts.add("jitter", o.jitter_ms, "ms: +- jitter of that delay");
  opts.add("loss", o.loss, "fraction of frames lost each way");
  opts.add("uplink", o.uplink_kbit, "kbit/s: each home's uplink");
  opts.add("homes", o.fleet.homes,
           "the fleet part instead: this many homes (each a real armtrack home) into one hospital; 0 = the "
           "parts above");
  opts.add("home-namespaces", o.fleet.namespaces,
           "with --homes: home namespaces (NATs) they are spread over");
  opts.add("fleet-session", o.fleet.session, "with --homes: s of each home's session");
  opts.add("keep", o.keep, "folder to keep the stores and logs in (default: a temporary one, removed)");
  if (auto st = opts.parse(argc, argv); st != live::ParseStatus::kRun)
    return st == live::ParseStatus::kExitOk ? 0 : 2;
  opts.print_effective();
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // each figure as it is measured, also into a file
  if (const auto why = wanemu::Testbed::unavailable(); !why.empty())
    return std::fprintf(stderr, "armtrack-bench-link: cannot run here: %s\n", why.c_str()), 2;
  const fs::path dir = o.keep.empty()
                           ? fs::temp_directory_path() / ("armtrack-bench-link-" + std::to_string(::getpid()))
                           : fs::path(o.keep);
  fs::create_directories(dir);
  int rc = 0;
  try {
    if (o.fleet.homes > 0) {
      o.fleet.delay_ms = o.delay_ms, o.fleet.jitter_ms = o.jitter_ms, o.fleet.loss = o.loss;
      o.fleet.uplink_kbit = o.uplink_kbit;
      rc = bench_link::run_fleet(o.fleet, dir.string());
      if (o.keep.empty()) fs::remove_all(dir);
      return rc;
    }
    wanemu::TestbedOptions t;
    t.homes = 3;
    t.up = {o.delay_ms, o.jitter_ms, o.loss, o.uplink_kbit, 64 * 1024};
    t.down = {o.delay_ms, o.jitter_ms, o.loss, 0.0, 64 * 1024};
    t.emulator = bin("wanemu");
    t.work_dir = dir.string();
    wanemu::Testbed tb(t);
    Bench b{o, dir.string(), tb, {}};
    b.run();
    for (bool ok : b.met) rc |= ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack-bench-link: %s\n", e.what());
    rc = 2;
  }
  if (o.keep.empty()) fs::remove_all(dir);
  return rc;
}
