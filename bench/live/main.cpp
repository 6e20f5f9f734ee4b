// armtrack-bench-live: the live system's figures, in one run.
//  1. End-to-end latency from IMU sample publication (its DDS source timestamp, carried in
//     ArmState.t_input_source_ns) to ArmState receipt here, with the IMU/detection publisher, the
//     fusion node and this receiver in separate processes on loopback, at 100 Hz: two DDS hops.
//     Receipt in a DATA_AVAILABLE listener, as the fusion node receives by default; the same with
//     waitsets (fusion-node --receive waitset) beside. Printed beside ddsperf ping/pong at 100 Hz
//     measured in the same run: one hop (ddsperf prints half its round trip).
//     Targets: median <= 200 us, p99 <= 2 ms.
//  2. Sustained load: one fusion process serving N (50) simulated patients at full rate (100 IMU +
//     25 detections per second each): arm-state rate per patient, deadline misses on its outputs
//     (this receiver's ArmState deadline status), latency, and the fusion process' CPU per patient.
//     Target: no deadline missed.
// Exits 1 when a target is missed.
#include <armtrack/dds/clock.hpp>
#include <armtrack/dds/listener.hpp>
#include <armtrack/dds/waitset.hpp>
#include <armtrack/live/health.hpp>
#include <armtrack/live/options.hpp>
#include <armtrack/live/process.hpp>
#include <armtrack/qos/topics.hpp>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <regex>
#include <thread>

using namespace armtrack;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {

struct BenchOptions {
  double seconds = 20.0;       // measured seconds of the latency run
  int64_t patients = 50;       // patients of the load run
  double load_seconds = 20.0;  // measured seconds of the load run
  bool ddsperf = true;         // measure ddsperf beside
};

std::string bin(const std::string& name) { return live::self_dir() + "/armtrack-" + name; }

struct Figures {
  double p50_us = NAN, p99_us = NAN, max_us = NAN;
  size_t n = 0;
};

std::string run_capture(const std::string& cmd) {
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> f(popen(cmd.c_str(), "r"), pclose);
  if (!f) return out;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), f.get())) out += buf.data();
  return out;
}

/// ddsperf ping 100Hz against a pong process (both in ddsperf's default listener mode): the median
/// over its per-second reports of the 50 % and 99 % figures. ddsperf reports one-way latency
/// already: it records half of each round trip (process_pong in ddsperf.c), so they are not halved
/// again here.
Figures ddsperf(double seconds) {
  live::Child pong("ddsperf-pong",
                   {"/usr/bin/ddsperf", "-D", std::to_string(static_cast<int>(seconds) + 4), "pong"},
                   "/dev/null");
  std::this_thread::sleep_for(300ms);
  const auto out = run_capture("/usr/bin/ddsperf -D " + std::to_string(static_cast<int>(seconds) + 1) +
                               " ping 100Hz 2>&1");
  pong.stop();
  std::regex line(
      R"(mean [0-9.]+us min [0-9.]+us 50% ([0-9.]+)us 90% [0-9.]+us 99% ([0-9.]+)us max ([0-9.]+)us)");
  std::vector<double> p50, p99, mx;
  for (auto it = std::sregex_iterator(out.begin(), out.end(), line); it != std::sregex_iterator(); ++it) {
    p50.push_back(std::stod((*it)[1]));
    p99.push_back(std::stod((*it)[2]));
    mx.push_back(std::stod((*it)[3]));
  }
  Figures f;
  if (p50.size() > 1) {  // the first report includes discovery
    p50.erase(p50.begin()), p99.erase(p99.begin()), mx.erase(mx.begin());
    auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    f.p50_us = median(p50);
    f.p99_us = median(p99);
    f.max_us = *std::max_element(mx.begin(), mx.end());
    f.n = p50.size();
  } else {
    std::fprintf(stderr, "bench-live: could not read ddsperf's output:\n%s\n", out.c_str());
  }
  return f;
}

std::string patient_list(const std::string& prefix, int64_t n) {
  std::string s;
  for (int64_t i = 1; i <= n; ++i) s += (i > 1 ? "," : "") + prefix + std::to_string(i);
  return s;
}

struct LoadResult {
  Figures latency;
  Figures to_fusion_write, second_hop;  // the two parts of `latency`
  std::map<std::string, uint64_t> per_patient;
  uint64_t deadline_missed = 0;
  double fusion_cpu_s = 0.0;
  double window_s = 0.0;
  bool fusion_alive = true;
};

/// How the fusion node and this receiver take samples (fusion-node --receive): listener (default,
/// on Cyclone's receive thread) or waitset (a hand-over to the application's thread per hop).
enum class Receive { kListener, kWaitset };
const char* name(Receive r) { return r == Receive::kListener ? "listener" : "waitset"; }

/// The ArmState receiver: takes and timestamps every sample when it is delivered (in a listener or
/// after a waitset wake-up), counting only while `measuring`.
struct Receiver {
  explicit Receiver(dds::Reader<armtrack_msg_ArmState>& r) : reader(r) {}
  void take() {
    const std::lock_guard lock(mutex);
    got.clear();
    try {  // called in a listener too: nothing may unwind through Cyclone's C code
      while (reader.take(got, 512) > 0) {
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench-live: taking ArmState failed: %s\n", e.what());
      return;
    }
    const int64_t now = dds::now_ns();
    if (!measuring) return;
    for (const auto& s : got) {
      if (!s.info.valid_data) continue;
      lat.add(static_cast<double>(now - s.data.t_input_source_ns) * 1e-3);
      // The fusion node writes ArmState with its publication time as the source timestamp.
      to_fusion_write.add(static_cast<double>(s.info.source_timestamp - s.data.t_input_source_ns) * 1e-3);
      second_hop.add(static_cast<double>(now - s.info.source_timestamp) * 1e-3);
      ++per_patient[s.data.patient_id];
    }
  }
  dds::Reader<armtrack_msg_ArmState>& reader;
  std::mutex mutex;
  bool measuring = false;
  live::LatencyStats lat{1 << 21};
  live::LatencyStats to_fusion_write{1 << 21};  ///< IMU publication -> ArmState write (hop 1 + the node)
  live::LatencyStats second_hop{1 << 21};       ///< ArmState write -> receipt here (hop 2)
  std::map<std::string, uint64_t> per_patient;
  std::vector<dds::Sample<armtrack_msg_ArmState>> got;
};

/// Runs feed + fusion node for `patients`, measures `seconds` after a warm-up.
LoadResult run(const std::string& sim, const std::string& prefix, int64_t patients, double seconds,
               Receive receive) {
  LoadResult r;
  const std::string list = patient_list(prefix, patients);
  dds::Participant p;
  auto topic = qos::make_topic<armtrack_msg_ArmState>(p);
  dds::Subscriber sub(p, qos::partition_qos("patient." + prefix + "*"));
  auto reader = qos::make_reader(sub, topic);
  Receiver rx(reader);
  dds::WaitSet ws(p);
  dds::ReadCondition cond(reader);
  dds::Listener listener([&rx](dds_entity_t) { rx.take(); });
  if (receive == Receive::kListener)
    reader.set_listener(listener.get());
  else
    ws.attach(cond, 1);
  const std::string logs = sim + "/..";
  live::Child fusion("fusion", {bin("fusion-node"), "--patients", list, "--receive", name(receive)},
                     logs + "/" + prefix + "-fusion.log");
  std::this_thread::sleep_for(1s);
  live::Child feed("feed",
                   {bin("live-feed"), "--session", sim, "--patients", list, "--open-session", "--imu",
                    "--detections", "--lead", "1.5", "--duration", std::to_string(seconds + 8)},
                   logs + "/" + prefix + "-feed.log");
  // Warm-up: discovery, session pick-up, the filters' first fixes and initialisation windows.
  auto wait_until = [&](Clock::time_point end) {
    while (Clock::now() < end) {
      if (receive == Receive::kListener) {
        std::this_thread::sleep_for(20ms);
      } else {
        ws.wait(20ms);
        rx.take();
      }
    }
  };
  wait_until(Clock::now() + 5s);
  const uint64_t dl0 = reader.requested_deadline_missed().total_count;
  const double cpu0 = fusion.cpu_seconds();
  const auto t0 = Clock::now();
  {
    const std::lock_guard lock(rx.mutex);
    rx.measuring = true;
  }
  wait_until(t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds)));
  {
    const std::lock_guard lock(rx.mutex);
    rx.measuring = false;
  }
  reader.set_listener(nullptr);
  const auto& lat = rx.lat;
  r.per_patient = rx.per_patient;
  r.window_s = std::chrono::duration<double>(Clock::now() - t0).count();
  r.fusion_cpu_s = fusion.cpu_seconds() - cpu0;
  r.deadline_missed = reader.requested_deadline_missed().total_count - dl0;
  r.fusion_alive = fusion.running();
  auto figures = [](const live::LatencyStats& l) -> Figures {
    return {l.percentile(0.5), l.percentile(0.99), l.max(), l.count()};
  };
  r.latency = figures(lat);
  r.to_fusion_write = figures(rx.to_fusion_write);
  r.second_hop = figures(rx.second_hop);
  feed.stop();
  fusion.stop();
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  BenchOptions o;
  live::Options opts("armtrack-bench-live",
                     "Live latency (IMU publication -> ArmState receipt) and 50-patient load.");
  opts.add("seconds", o.seconds, "measured seconds of the latency run");
  opts.add("patients", o.patients, "patients of the load run");
  opts.add("load-seconds", o.load_seconds, "measured seconds of the load run");
  opts.add("ddsperf", o.ddsperf, "measure ddsperf ping/pong at 100 Hz beside");
  if (auto st = opts.parse(argc, argv); st != live::ParseStatus::kRun)
    return st == live::ParseStatus::kExitOk ? 0 : 2;
  live::default_to_loopback_config();
  const std::string dir = "/tmp/armtrack-bench-live-" + std::to_string(::getpid());
  const std::string sim = dir + "/sim";
  std::filesystem::create_directories(dir);
  const double sim_s = std::max(o.seconds, o.load_seconds) + 20;
  live::Child simulate("sim",
                       {bin("sim"), "--pattern", "circle", "--duration", std::to_string(sim_s), "-o", sim},
                       dir + "/sim.log");
  if (simulate.wait(300s) != 0) {
    std::fprintf(stderr, "bench-live: armtrack sim failed (%s/sim.log)\n", dir.c_str());
    return 1;
  }
  const std::string tag = std::to_string(::getpid());
  std::printf("armtrack-bench-live: loopback, separate processes (feed -> fusion node -> this receiver)\n");
  const LoadResult one = run(sim, "BL" + tag + "x", 1, o.seconds, Receive::kListener);
  const LoadResult one_ws = run(sim, "BL" + tag + "w", 1, o.seconds, Receive::kWaitset);
  const Figures perf = o.ddsperf ? ddsperf(o.seconds) : Figures{};
  std::printf(
      "\n1. latency IMU publication -> ArmState receipt, 1 patient at 100 Hz, %zu states over %.0f s\n",
      one.latency.n, one.window_s);
  std::printf("   %-34s %10s %10s %10s\n", "", "median us", "p99 us", "max us");
  std::printf("   %-34s %10.1f %10.1f %10.1f   target median <= 200, p99 <= 2000\n",
              "armtrack, listeners (the default)", one.latency.p50_us, one.latency.p99_us,
              one.latency.max_us);
  std::printf("   %-34s %10.1f %10.1f %10.1f   (hop 1 + the node's estimate, to its write call)\n",
              "  of which: to the fusion's write", one.to_fusion_write.p50_us, one.to_fusion_write.p99_us,
              one.to_fusion_write.max_us);
  std::printf("   %-34s %10.1f %10.1f %10.1f   (hop 2 alone)\n", "  of which: write -> receipt",
              one.second_hop.p50_us, one.second_hop.p99_us, one.second_hop.max_us);
  std::printf("   %-34s %10.1f %10.1f %10.1f   (--receive waitset: a thread hand-over per hop)\n",
              "armtrack, waitsets", one_ws.latency.p50_us, one_ws.latency.p99_us, one_ws.latency.max_us);
  std::printf("   %-34s %10.1f %10.1f %10.1f   (same run, ONE hop; ddsperf prints half its round trip)\n",
              "ddsperf ping 100Hz / pong", perf.p50_us, perf.p99_us, perf.max_us);
  const bool latency_ok = one.latency.n > 0 && one.latency.p50_us <= 200.0 && one.latency.p99_us <= 2000.0;

  const LoadResult load = run(sim, "BL" + tag + "p", o.patients, o.load_seconds, Receive::kListener);
  uint64_t min_n = UINT64_MAX, total = 0;
  for (int64_t i = 1; i <= o.patients; ++i) {
    const auto it = load.per_patient.find("BL" + tag + "p" + std::to_string(i));
    const uint64_t n = it == load.per_patient.end() ? 0 : it->second;
    min_n = std::min(min_n, n);
    total += n;
  }
  const double cpu_pct = 100.0 * load.fusion_cpu_s / load.window_s;
  std::printf(
      "\n2. sustained load: %lld patients in one fusion process, %.0f s (each 100 IMU + 25 detections/s)\n",
      static_cast<long long>(o.patients), load.window_s);
  std::printf("   arm states %llu (%.1f /s per patient; slowest patient %.1f /s)\n",
              static_cast<unsigned long long>(total),
              static_cast<double>(total) / load.window_s / static_cast<double>(o.patients),
              static_cast<double>(min_n) / load.window_s);
  std::printf("   deadline missed on the fusion outputs: %llu   (target 0)\n",
              static_cast<unsigned long long>(load.deadline_missed));
  std::printf("   latency median %.1f us, p99 %.1f us, max %.1f us\n", load.latency.p50_us,
              load.latency.p99_us, load.latency.max_us);
  std::printf("   fusion process CPU %.1f %% of a core in total, %.2f %% per patient\n", cpu_pct,
              cpu_pct / static_cast<double>(o.patients));
  const bool load_ok =
      load.deadline_missed == 0 && load.fusion_alive && static_cast<double>(min_n) / load.window_s > 95.0;
  std::printf("\nresult: latency %s, load %s\n", latency_ok ? "met" : "MISSED", load_ok ? "met" : "MISSED");
  std::filesystem::remove_all(sim);
  return latency_ok && load_ok ? 0 : 1;
}
