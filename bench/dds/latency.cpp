// armtrack-bench-dds: publish -> receive latency of ImuSample between two processes on loopback, at
// 100 Hz and 1 kHz, beside Cyclone's own ddsperf ping/pong at the same rate and sample size measured
// in the same invocation (ddsperf prints one-way = half its round trip, both sides on waitsets, as
// here). Exits 1 when armtrack's median is
// more than 1.5x ddsperf's at either rate. Usage: armtrack-bench-dds [SECONDS_PER_ROUND [ROUNDS]].
//
// armtrack's one-way latency is measured directly: receipt time minus the sample's source timestamp,
// both CLOCK_REALTIME on the same host.
#include <unistd.h>
#include <armtrack/dds/clock.hpp>
#include <armtrack/dds/waitset.hpp>
#include <armtrack/qos/topics.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "../../tests/integration/common/process.hpp"

using namespace armtrack;
using namespace std::chrono_literals;

namespace {

struct Stats {
  double p50_us = 0, p99_us = 0;
  size_t n = 0;
};

Stats stats(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.p50_us = v[v.size() / 2];
  s.p99_us = v[std::min(v.size() - 1, static_cast<size_t>(0.99 * static_cast<double>(v.size())))];
  return s;
}

Stats median_of(const std::vector<Stats>& v) {
  std::vector<double> p50, p99;
  Stats s;
  for (const auto& x : v) {
    if (x.n == 0) continue;
    p50.push_back(x.p50_us);
    p99.push_back(x.p99_us);
    s.n += x.n;
  }
  if (p50.empty()) return s;
  s.p50_us = stats(p50).p50_us;
  s.p99_us = stats(p99).p50_us;
  return s;
}

int run_publisher(const std::string& partition, double rate_hz, double seconds) {
  dds::Participant p;
  auto topic = qos::make_topic<armtrack_msg_ImuSample>(p);
  dds::Publisher pub(p, qos::partition_qos(partition));
  auto writer = qos::make_writer(pub, topic);
  if (!writer.wait_for_readers(1, DDS_SECS(20))) return 3;
  std::this_thread::sleep_for(300ms);  // let discovery settle on both sides
  armtrack_msg_ImuSample s{};
  std::snprintf(s.patient_id, sizeof s.patient_id, "BENCH");
  s.q_W_B.w = 1;
  const auto period = std::chrono::nanoseconds(static_cast<int64_t>(1e9 / rate_hz));
  const long n = static_cast<long>(rate_hz * seconds);
  auto next = std::chrono::steady_clock::now();
  for (long i = 0; i < n; ++i) {
    s.sequence_number = static_cast<uint64_t>(i);
    s.t_meas_ns = dds::now_ns();
    writer.write(s, s.t_meas_ns);
    next += period;
    std::this_thread::sleep_until(next);
  }
  std::this_thread::sleep_for(300ms);
  return 0;
}

// Echoes every ImuSample of PARTITION back on PARTITION.pong (ping/pong, as ddsperf does).
int run_pong(const std::string& partition, double seconds) {
  dds::Participant p;
  auto topic = qos::make_topic<armtrack_msg_ImuSample>(p);
  dds::Subscriber sub(p, qos::partition_qos(partition));
  dds::Publisher pub(p, qos::partition_qos(partition + ".pong"));
  auto reader = qos::make_reader(sub, topic);
  auto writer = qos::make_writer(pub, topic);
  dds::WaitSet ws(p);
  dds::ReadCondition rc(reader);
  ws.attach(rc, 1);
  std::vector<dds::Sample<armtrack_msg_ImuSample>> got;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds + 20);
  while (std::chrono::steady_clock::now() < end) {
    ws.wait(200ms);
    got.clear();
    reader.take(got);
    for (const auto& s : got)
      if (s.info.valid_data) writer.write(s.data, s.info.source_timestamp);
  }
  return 0;
}

// Round trip through a pong process, halved: the same method as ddsperf's figure.
Stats measure_armtrack_pingpong(const std::string& self, double rate_hz, double seconds) {
  const std::string partition =
      "bench.pingpong." + std::to_string(::getpid()) + "." + std::to_string(static_cast<int>(rate_hz));
  dds::Participant p;
  auto topic = qos::make_topic<armtrack_msg_ImuSample>(p);
  dds::Publisher pub(p, qos::partition_qos(partition));
  dds::Subscriber sub(p, qos::partition_qos(partition + ".pong"));
  auto writer = qos::make_writer(pub, topic);
  auto reader = qos::make_reader(sub, topic);
  dds::WaitSet ws(p);
  dds::ReadCondition rc(reader);
  ws.attach(rc, 1);
  armtrack::testing::Process pong({self, "--pong", partition, std::to_string(seconds)});
  Stats none;
  if (!writer.wait_for_readers(1, DDS_SECS(20))) return none;
  const auto match_end = std::chrono::steady_clock::now() + 20s;
  while (reader.subscription_matched().current_count < 1 && std::chrono::steady_clock::now() < match_end)
    std::this_thread::sleep_for(10ms);
  std::this_thread::sleep_for(300ms);
  armtrack_msg_ImuSample s{};
  std::snprintf(s.patient_id, sizeof s.patient_id, "BENCH");
  s.q_W_B.w = 1;
  const auto period = std::chrono::nanoseconds(static_cast<int64_t>(1e9 / rate_hz));
  const long n = static_cast<long>(rate_hz * seconds);
  std::vector<double> half_rtt_us;
  std::vector<dds::Sample<armtrack_msg_ImuSample>> got;
  auto next = std::chrono::steady_clock::now();
  for (long i = 0; i < n; ++i) {
    s.sequence_number = static_cast<uint64_t>(i);
    s.t_meas_ns = dds::now_ns();
    writer.write(s, s.t_meas_ns);
    next += period;
    // Wait for the echo (or the next period), like ddsperf's ping at a fixed rate.
    while (std::chrono::steady_clock::now() < next) {
      const auto left = next - std::chrono::steady_clock::now();
      ws.wait(std::chrono::duration_cast<std::chrono::nanoseconds>(left));
      got.clear();
      reader.take(got);
      const int64_t now = dds::now_ns();
      for (const auto& e : got)
        if (e.info.valid_data) half_rtt_us.push_back(static_cast<double>(now - e.data.t_meas_ns) / 2e3);
    }
  }
  pong.signal(SIGKILL);
  pong.wait(5s);
  const size_t skip = std::min(half_rtt_us.size(), static_cast<size_t>(rate_hz * 0.2));
  return stats(std::vector<double>(half_rtt_us.begin() + static_cast<long>(skip), half_rtt_us.end()));
}

Stats measure_armtrack(const std::string& self, double rate_hz, double seconds) {
  const std::string partition =
      "bench.latency." + std::to_string(::getpid()) + "." + std::to_string(static_cast<int>(rate_hz));
  dds::Participant p;
  auto topic = qos::make_topic<armtrack_msg_ImuSample>(p);
  dds::Subscriber sub(p, qos::partition_qos(partition));
  auto reader = qos::make_reader(sub, topic);
  dds::WaitSet ws(p);
  dds::ReadCondition rc(reader);
  ws.attach(rc, 1);
  armtrack::testing::Process pub(
      {self, "--publish", partition, std::to_string(rate_hz), std::to_string(seconds)});
  std::vector<double> lat_us;
  std::vector<dds::Sample<armtrack_msg_ImuSample>> got;
  const long expected = static_cast<long>(rate_hz * seconds);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds + 25);
  while (static_cast<long>(lat_us.size()) < expected && std::chrono::steady_clock::now() < end) {
    ws.wait(200ms);
    got.clear();
    reader.take(got);
    const int64_t now = dds::now_ns();
    for (const auto& s : got)
      if (s.info.valid_data) lat_us.push_back(static_cast<double>(now - s.info.source_timestamp) / 1e3);
  }
  pub.wait(10s);
  // Skip the first samples (discovery and first-use effects), as ddsperf's steady state does.
  const size_t skip = std::min(lat_us.size(), static_cast<size_t>(rate_hz * 0.2));
  return stats(std::vector<double>(lat_us.begin() + static_cast<long>(skip), lat_us.end()));
}

std::string run_capture(const std::string& cmd) {
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> f(popen(cmd.c_str(), "r"), pclose);
  if (!f) return out;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), f.get())) out += buf.data();
  return out;
}

// ddsperf prints one line per second: "... size N mean Xus min Xus 50% Xus 90% Xus 99% Xus max ...".
// Those are one-way figures already: ddsperf records half of each round trip (process_pong in
// ddsperf.c), so they are not halved again. The figure is the median over those seconds.
Stats measure_ddsperf(double rate_hz, int seconds, size_t size) {
  const std::string rate = std::to_string(static_cast<int>(rate_hz)) + "Hz";
  armtrack::testing::Process pong(
      {"/bin/sh", "-c",
       "exec /usr/bin/ddsperf -D " + std::to_string(seconds + 4) + " pong waitset >/dev/null 2>&1"});
  std::this_thread::sleep_for(300ms);
  const auto out = run_capture("/usr/bin/ddsperf -D " + std::to_string(seconds + 1) + " ping " + rate +
                               " size " + std::to_string(size) + " waitset 2>&1");
  pong.signal(SIGTERM);
  pong.wait(5s);
  std::regex line(R"(size \d+ mean [0-9.]+us min [0-9.]+us 50% ([0-9.]+)us 90% [0-9.]+us 99% ([0-9.]+)us)");
  std::vector<double> p50, p99;
  for (auto it = std::sregex_iterator(out.begin(), out.end(), line); it != std::sregex_iterator(); ++it) {
    p50.push_back(std::stod((*it)[1]));
    p99.push_back(std::stod((*it)[2]));
  }
  if (p50.size() > 1) {  // the first second includes discovery
    p50.erase(p50.begin());
    p99.erase(p99.begin());
  }
  Stats s;
  s.n = p50.size();
  if (s.n > 0) {
    s.p50_us = stats(p50).p50_us;
    s.p99_us = stats(p99).p50_us;
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 4 && std::string(argv[1]) == "--pong") return run_pong(argv[2], std::atof(argv[3]));
  if (argc >= 5 && std::string(argv[1]) == "--publish")
    return run_publisher(argv[2], std::atof(argv[3]), std::atof(argv[4]));
  if (std::getenv("CYCLONEDDS_URI") == nullptr) {
    const auto cfg = std::filesystem::canonical(std::filesystem::path(argv[0]).parent_path()) /
                     "../../config/cyclonedds-loopback.xml";
    if (std::filesystem::exists(cfg)) setenv("CYCLONEDDS_URI", ("file://" + cfg.string()).c_str(), 1);
  }
  const std::string self = std::filesystem::canonical("/proc/self/exe").string();
  const double seconds = argc > 1 ? std::atof(argv[1]) : 4.0;
  const int rounds = argc > 2 ? std::atoi(argv[2]) : 3;
  std::printf(
      "ImuSample publish -> receive latency, two processes on loopback (%zu-byte samples, %.0f s per rate)\n",
      sizeof(armtrack_msg_ImuSample), seconds);
  std::printf(
      "one-way figures; ping/pong = half the round trip (ddsperf's method); the ratio compares the two\n");
  std::printf("ping/pong medians. 'direct' is receipt time minus source timestamp (same host clock).\n\n");
  std::printf("%-7s %-26s %-26s %-26s %s\n", "rate", "armtrack ping/pong p50/p99",
              "ddsperf ping/pong p50/p99", "armtrack direct p50/p99", "ratio");
  bool ok = true;
  for (double rate : {100.0, 1000.0}) {
    // Interleaved rounds, median of the round figures: the load of a shared machine drifts, and
    // both sides should see the same drift.
    std::vector<Stats> as, ds, directs;
    for (int round = 0; round < rounds; ++round) {
      as.push_back(measure_armtrack_pingpong(self, rate, seconds));
      ds.push_back(measure_ddsperf(rate, static_cast<int>(seconds), sizeof(armtrack_msg_ImuSample)));
      directs.push_back(measure_armtrack(self, rate, seconds));
    }
    const Stats a = median_of(as), d = median_of(ds), direct = median_of(directs);
    const double ratio = d.p50_us > 0 ? a.p50_us / d.p50_us : 0;
    const bool pass = a.n > 0 && d.n > 0 && ratio <= 1.5;
    ok = ok && pass;
    std::printf("%-7s %9.1f / %9.1f us    %9.1f / %9.1f us    %9.1f / %9.1f us    %5.2fx %s\n",
                (std::to_string(static_cast<int>(rate)) + "Hz").c_str(), a.p50_us, a.p99_us, d.p50_us,
                d.p99_us, direct.p50_us, direct.p99_us, ratio, pass ? "ok" : "MISSED (goal <= 1.5x)");
  }
  return ok ? 0 : 1;
}
