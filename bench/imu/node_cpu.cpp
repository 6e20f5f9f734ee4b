// The IMU node's CPU at 100 Hz: armtrack-imu-node replays an MTi-encoded candump log at its recorded
// speed (as from a bus) and publishes ImuSample to a reader in this process over loopback DDS; its
// CPU time over the steady part of the run, as a share of one core. Target: under 1 %.
#include <armtrack/live/process.hpp>
#include <armtrack/qos/topics.hpp>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <thread>
#include <vector>

#include "bench.hpp"

namespace armtrack::bench_imu {

using namespace std::chrono_literals;

namespace {
/// The floor on this machine: CPU share of a thread that does nothing but wake up 100 times a second.
double sleep_loop_floor_pct(double seconds) {
  double pct = -1;
  std::thread t([&] {
    timespec c0{}, c1{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
    auto next = std::chrono::steady_clock::now();
    const int n = static_cast<int>(seconds * 100);
    for (int i = 0; i < n; ++i) {
      next += 10ms;
      std::this_thread::sleep_until(next);
    }
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
    const double cpu =
        static_cast<double>(c1.tv_sec - c0.tv_sec) + 1e-9 * static_cast<double>(c1.tv_nsec - c0.tv_nsec);
    pct = 100.0 * cpu / seconds;
  });
  t.join();
  return pct;
}
}  // namespace

int run_node_cpu() {
  namespace fs = std::filesystem;
  std::printf("\nIMU node at 100 Hz from a candump replay (recorded speed), loopback DDS, one reader\n");
  live::default_to_loopback_config();
  const fs::path dir = fs::temp_directory_path() / ("armtrack-bench-imu-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string bin = live::self_dir() + "/armtrack-";
  constexpr double kSeconds = 20.0;
  live::Child sim("sim",
                  {bin + "sim", "--pattern", "circle", "--duration", std::to_string(kSeconds + 4), "-o",
                   (dir / "sim").string()},
                  (dir / "sim.log").string());
  if (sim.wait(120s) != 0) {
    std::printf("  armtrack sim failed (%s)\n", (dir / "sim.log").c_str());
    return 1;
  }
  live::Child enc("encode",
                  {bin + "can", "encode", (dir / "sim/imu.csv").string(), "-o", (dir / "imu.log").string()},
                  (dir / "encode.log").string());
  if (enc.wait(60s) != 0) {
    std::printf("  armtrack can encode failed (%s)\n", (dir / "encode.log").c_str());
    return 1;
  }
  const std::string patient = "BI" + std::to_string(::getpid());
  dds::Participant p;
  dds::Subscriber sub(p, qos::partition_qos(qos::patient_partition(patient)));
  auto topic = qos::make_topic<armtrack_msg_ImuSample>(p);
  auto reader = qos::make_reader(sub, topic);
  live::Child node("imu-node",
                   {bin + "imu-node", "--candump", (dir / "imu.log").string(), "--patient", patient},
                   (dir / "imu-node.log").string());
  std::vector<dds::Sample<armtrack_msg_ImuSample>> got;
  size_t received = 0;
  auto drain_for = [&](std::chrono::milliseconds d) {
    const auto end = std::chrono::steady_clock::now() + d;
    while (std::chrono::steady_clock::now() < end) {
      std::this_thread::sleep_for(50ms);
      got.clear();
      while (reader.take(got, 512) > 0) {
      }
      for (const auto& s : got) received += s.info.valid_data ? 1 : 0;
    }
  };
  drain_for(3s);  // start-up (participant, discovery, DBC) is not the steady cost
  const double cpu0 = node.cpu_seconds();
  const size_t n0 = received;
  const auto t0 = std::chrono::steady_clock::now();
  drain_for(std::chrono::milliseconds(static_cast<int64_t>((kSeconds - 6) * 1e3)));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = node.cpu_seconds() - cpu0;
  const size_t n = received - n0;
  const bool alive = node.running();
  node.stop();
  std::error_code ec;
  fs::remove_all(dir, ec);
  if (!alive || cpu < 0 || n == 0) {
    std::printf("  the node did not run through the measurement (%zu samples received)\n", n);
    return 1;
  }
  const double pct = 100.0 * cpu / wall;
  const bool ok = pct < 1.0;
  std::printf("  %zu samples in %.1f s (%.1f /s); node CPU %.3f s = %.2f %% of a core   target < 1 %%  %s\n",
              n, wall, static_cast<double>(n) / wall, cpu, pct, ok ? "ok" : "MISSED");
  std::printf("  for scale, on this machine: a thread that only wakes up 100 times a second uses %.2f %%\n",
              sleep_loop_floor_pct(5.0));
  return ok ? 0 : 1;
}

}  // namespace armtrack::bench_imu
