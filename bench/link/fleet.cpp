// The fleet part of armtrack-bench-link: many homes into one hospital process, as a hospital would
// serve them. Each home is a real `armtrack home --simulate circle` (its recorder, fusion node,
// simulated sensors and link, each its own process), not a lighter stand-in: measured here on the
// loaded 2-core machine, one home costs about 5 % of a core (recorder 1.8 %, fusion 1.7 %, feed 1.2 %,
// the link a little more once connected), so 20 of them fit beside the hospital, and what the hospital
// receives is exactly what a home sends (live ArmState at 25 Hz, NodeHealth, SessionInfo, the recorded
// rows trickled every second). The homes of one namespace share its NAT, as homes behind a carrier's
// NAT do; each keeps its own uplink's rate (the namespace's emulated uplink carries homes x --uplink),
// its own local bus (a DDS domain of its own on the namespace's loopback) and its own store.
#include "fleet.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "scenario.hpp"

namespace armtrack::bench_link {

using namespace std::chrono_literals;
using wanemu::bin;

namespace {

// The machine's CPU time so far (/proc/stat): busy and in all, in clock ticks.
std::pair<double, double> machine_ticks() {
  std::istringstream in(wanemu::read_file("/proc/stat"));
  std::string cpu;
  double v = 0, busy = 0, all = 0;
  in >> cpu;
  for (int k = 0; k < 8 && in >> v; ++k) all += v, busy += (k == 3 || k == 4) ? 0 : v;  // idle, iowait
  return {busy, all};
}

std::string load_avg() { return wanemu::read_file("/proc/loadavg").substr(0, 14); }

std::string patient(int i) {
  char b[32];
  std::snprintf(b, sizeof b, "pat-fleet-%02d", i + 1);
  return b;
}

struct Fleet {
  const FleetOptions& o;
  std::string d;
  wanemu::Testbed& tb;
  std::vector<std::string> patients;
  std::vector<wanemu::Process> homes;
  double busy_ = NAN;  // the machine's cores' busy fraction while every session was live

  int n() const { return static_cast<int>(o.homes); }
  std::string status_file() const { return d + "/hospital.json"; }
  std::string final_status() const { return d + "/hospital-final.json"; }
  int ns_of(int i) const { return static_cast<int>(i % o.namespaces) + 1; }

  wanemu::Process hospital() {
    std::string list;
    for (const auto& p : patients) list += (list.empty() ? "" : ",") + p;
    std::vector<std::string> argv = {bin("hospital"),    "--pki",       d + "/pki",
                                     "--patients",       list,          "--db",
                                     d + "/hospital.db", "--port",      "7400",
                                     "--dds-port",       "7401",        "--status-file",
                                     status_file(),      "--delay-log", d + "/hospital-delays.csv"};
    return wanemu::start("hospital", tb.in(tb.hospital_ns(), argv), d + "/hospital.log",
                         {{"CYCLONEDDS_URI", wanemu::bus_config(d + "/hospital-bus.xml", 0)}});
  }
  // Home i: in namespace ns_of(i), on local DDS domain i + 1 (the homes of a namespace share its
  // loopback; their buses must not meet).
  wanemu::Process home(int i) {
    const std::string h = d + "/home" + std::to_string(i + 1);
    const auto argv = wanemu::home_command(patients[static_cast<std::size_t>(i)],
                                           d + "/pki/homes/" + patients[static_cast<std::size_t>(i)], 7400, h,
                                           o.session, i + 1, 600);
    return wanemu::start("home" + std::to_string(i + 1), tb.in(tb.home_ns(ns_of(i)), argv), h + ".log",
                         {{"CYCLONEDDS_URI", wanemu::bus_config(h + "-bus.xml", i + 1)}});
  }
  int live_count() const {
    int n = 0;
    for (const auto& p : patients) n += wanemu::patient_status(status_file(), p).value("live_arm", 0) > 100;
    return n;
  }

  int run() {
    must(bin("pki") + " init --dir " + d + "/pki > /dev/null");
    for (const auto& p : patients)
      must(bin("pki") + " enroll --dir " + d + "/pki --patient " + p + " > /dev/null");
    std::printf("fleet: %lld homes in %lld namespaces (%lld behind each NAT), %.0f s sessions, load %s\n",
                static_cast<long long>(n()), static_cast<long long>(o.namespaces),
                static_cast<long long>(n() / o.namespaces), o.session, load_avg().c_str());
    auto hosp = hospital();
    const std::int64_t t0 = wall_ns();
    for (int i = 0; i < n(); ++i) {
      homes.push_back(home(i));
      std::this_thread::sleep_for(std::chrono::duration<double>(o.stagger));
    }
    const bool all_live = wanemu::wait_until([&] { return live_count() == n(); }, 180s);
    const std::int64_t t_live = wall_ns();
    const double cpu_live0 = hosp->cpu_seconds();
    const auto ticks0 = machine_ticks();
    std::printf("%d of %d homes live at the hospital %.1f s after the first started\n", live_count(), n(),
                since_s(t0));
    // The live window: until the first home's session ends (it then only sends what is left).
    const auto first_end = std::chrono::duration<double>(o.session - since_s(t0) + 5);
    if (first_end.count() > 0) std::this_thread::sleep_for(first_end);
    const double cpu_live = hosp->cpu_seconds() - cpu_live0, live_s = since_s(t_live);
    const auto ticks1 = machine_ticks();
    busy_ = (ticks1.first - ticks0.first) / std::max(1.0, ticks1.second - ticks0.second);
    std::vector<int> rc;
    for (auto& h : homes) rc.push_back(h->wait(900s));
    std::this_thread::sleep_for(2s);  // the status file's next second
    const double cpu = hosp->cpu_seconds(), wall = since_s(t0);
    std::filesystem::copy_file(status_file(), final_status(),
                               std::filesystem::copy_options::overwrite_existing);
    hosp->stop();
    return report(all_live, rc, cpu, wall, cpu_live, live_s, t_live);
  }

  int report(bool all_live, const std::vector<int>& rc, double cpu, double wall, double cpu_live,
             double live_s, std::int64_t t_live) {
    std::printf("\n%-13s %8s %9s %9s %9s %6s  %s\n", "patient", "deadline", "delay p50", "delay p99",
                "ArmStates", "exit", "sessions at the hospital vs the home's");
    std::uint64_t misses = 0;
    std::size_t lost = 0, failed = 0;
    std::vector<double> all;
    for (int i = 0; i < n(); ++i) {
      const auto& p = patients[static_cast<std::size_t>(i)];
      const auto st = wanemu::patient_status(final_status(), p);
      const auto missed = st.value("deadline_missed", std::uint64_t{0});
      misses += missed;
      const auto v = wanemu::delays(d + "/hospital-delays.csv", p, {{0, t_live}});
      all.insert(all.end(), v.begin(), v.end());
      const auto diffs =
          wanemu::differences(d + "/home" + std::to_string(i + 1) + "/home.db", d + "/hospital.db");
      lost += diffs.size();
      failed += rc[static_cast<std::size_t>(i)] != 0;
      std::printf("%-13s %8llu %9.1f %9.1f %9zu %6d  %s\n", p.c_str(),
                  static_cast<unsigned long long>(missed), wanemu::percentile(v, 0.5),
                  wanemu::percentile(v, 0.99), v.size(), rc[static_cast<std::size_t>(i)],
                  diffs.empty() ? "identical" : "DIFFER");
      for (const auto& diff : diffs) std::printf("  LOSS %s\n", diff.c_str());
    }
    std::printf("\nlive delay, all patients, once all were live: p50 %.1f ms, p99 %.1f ms (%zu ArmStates)\n",
                wanemu::percentile(all, 0.5), wanemu::percentile(all, 0.99), all.size());
    std::printf("hospital CPU: %.1f %% of a core over %.0f s for %d patients: %.2f %% per patient\n",
                100 * cpu / wall, wall, n(), 100 * cpu / wall / static_cast<double>(n()));
    std::printf("  while all %d sessions were live (%.0f s): %.1f %% of a core, %.2f %% per patient\n", n(),
                live_s, 100 * cpu_live / live_s, 100 * cpu_live / live_s / static_cast<double>(n()));
    std::printf(
        "the machine meanwhile: its %u cores %.0f %% busy (the homes, the hospital, the emulator, and "
        "whatever else runs); load at the end %s\n\ntargets:\n",
        std::thread::hardware_concurrency(), 100 * busy_, load_avg().c_str());
    const bool no_miss = misses == 0 && all_live, no_loss = lost == 0 && failed == 0;
    const std::string of = std::to_string(n()) + " homes: ";
    std::printf("  %-58s %s\n", (of + "0 deadline misses at the hospital").c_str(),
                no_miss ? "met" : "MISSED");
    std::printf("  %-58s %s\n", (of + "0 loss (every session identical)").c_str(),
                no_loss ? "met" : "MISSED");
    return no_miss && no_loss ? 0 : 1;
  }
};

}  // namespace

int run_fleet(const FleetOptions& o, const std::string& dir) {
  if (o.homes < 1 || o.namespaces < 1 || o.homes % o.namespaces != 0 || o.homes > 60)
    throw std::invalid_argument("--homes (1..60) must be a multiple of --home-namespaces, got " +
                                std::to_string(o.homes) + " and " + std::to_string(o.namespaces));
  const double per_ns = static_cast<double>(o.homes / o.namespaces);
  wanemu::TestbedOptions t;
  t.homes = static_cast<int>(o.namespaces);
  t.up = {o.delay_ms, o.jitter_ms, o.loss, o.uplink_kbit * per_ns,
          static_cast<std::size_t>(64 * 1024 * per_ns)};
  t.down = {o.delay_ms, o.jitter_ms, o.loss, 0.0, static_cast<std::size_t>(64 * 1024 * per_ns)};
  t.emulator = bin("wanemu");
  t.work_dir = dir;
  wanemu::Testbed tb(t);
  Fleet f{o, dir, tb, {}, {}, NAN};
  for (int i = 0; i < o.homes; ++i) f.patients.push_back(patient(i));
  return f.run();
}

}  // namespace armtrack::bench_link
