// armtrack-bench-soak: a long session through the whole live system, as deployed: the recorder,
// the session opener, the fusion node and the IMU (100 Hz) and detection (25 Hz) feeds of a
// simulated 10-minute session played on loop, each its own process on loopback DDS.
//  - every minute: each process's RSS (VmRSS) and CPU (share of one core over the minute), the
//    store's size (database + WAL), its rows, and deadline misses so far;
//  - every 10-minute block: latency p50/p99 from the IMU sample's publication (its DDS source
//    timestamp, carried in ArmState.t_input_source_ns) to the ArmState's receipt here.
// Targets (the 2-hour run): RSS growth after the first 10 minutes <= 1 MiB/h per node; the last
// block's p99 within 1.5x the first's; no deadline missed; store size linear in samples (bytes per
// sample printed, with the fit's r^2). Exits 1 on a miss. --duration S for shorter runs (the RSS
// slope is then fitted after the first third). The recorder's RSS holds SQLite's page cache, which
// grows to its bound (--cache-mib, 8 MiB for one patient as at home) with the store: its slope once
// the store is larger is printed beside.
// A stall watch (a real-time thread that asks to wake every millisecond) notes every moment the whole
// machine stopped for 30 ms or more (with a 10 ms sample period, a stop of 40 ms misses the 50 ms deadline);
// deadline misses right after one are told apart from the others (on the shared 2-core VM the guest stops for
// ~100 ms at a time while it is loaded).
#include <pthread.h>
#include <sched.h>
#include <sqlite3.h>
#include <unistd.h>
#include <armtrack/dds/clock.hpp>
#include <armtrack/dds/listener.hpp>
#include <armtrack/live/options.hpp>
#include <armtrack/live/process.hpp>
#include <armtrack/live/signals.hpp>
#include <armtrack/qos/topics.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

using namespace armtrack;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

// The recorder's page cache bound for one patient (its default, store::OpenOptions::kHomeCacheMib).
constexpr int kRecorderCacheMib = 8;

struct SoakOptions {
  double duration = 7200.0;  // s of the session
  double interval = 60.0;    // s between the per-minute lines
  double block = 600.0;      // s per latency block
  double folder = 600.0;     // s of the simulated session played on loop
  std::string keep;          // folder to keep the store and logs in ("" = a temporary one, removed)
};

std::string bin(const std::string& name) { return live::self_dir() + "/armtrack-" + name; }

double rss_mib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  double kib = NAN;
  while (in >> key)
    if (key == "VmRSS:") {
      in >> kib;
      break;
    }
  return kib / 1024.0;
}

std::uint64_t store_rows(const fs::path& db) {
  sqlite3* h = nullptr;
  std::uint64_t n = 0;
  if (sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_busy_timeout(h, 2000);
    sqlite3_stmt* s = nullptr;
    const char* sql =
        "SELECT (SELECT count(*) FROM imu_samples) + (SELECT count(*) FROM detections) + "
        "(SELECT count(*) FROM arm_states) + (SELECT count(*) FROM node_health)";
    if (sqlite3_prepare_v2(h, sql, -1, &s, nullptr) == SQLITE_OK && sqlite3_step(s) == SQLITE_ROW)
      n = static_cast<std::uint64_t>(sqlite3_column_int64(s, 0));
    sqlite3_finalize(s);
  }
  sqlite3_close(h);
  return n;
}

double file_mib(const fs::path& f) {
  std::error_code ec;
  const auto n = fs::file_size(f, ec);
  return ec ? 0.0 : static_cast<double>(n) / (1024.0 * 1024.0);
}

/// Least-squares slope and r^2 of y over x.
std::pair<double, double> fit(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  if (x.size() < 2) return {NAN, NAN};
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (size_t i = 0; i < x.size(); ++i)
    sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i], syy += y[i] * y[i];
  const double cov = sxy - sx * sy / n, vx = sxx - sx * sx / n, vy = syy - sy * sy / n;
  return {cov / vx, vy > 0 ? cov * cov / (vx * vy) : 1.0};
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

/// ArmState latencies (publication of the IMU sample -> receipt here), taken in a listener.
struct Latencies {
  std::mutex mutex;
  std::vector<double> us;
  std::uint64_t states = 0;
};

// A thread that sleeps 1 ms at a time at real-time priority (when allowed) and keeps each wake-up
// that came 30 ms or more late: only the machine itself stopping (a VM whose virtual CPUs the host
// does not run) delays a real-time thread that long; a deadline of 50 ms is missed by a stop of 40.
class StallWatch {
 public:
  struct Stall {
    std::int64_t end_ns;
    double ms;
  };
  StallWatch() : thread_([this] { run(); }) {
    sched_param p{};
    p.sched_priority = 20;
    realtime_ = pthread_setschedparam(thread_.native_handle(), SCHED_FIFO, &p) == 0;
  }
  ~StallWatch() {
    stop_ = true;
    thread_.join();
  }
  StallWatch(const StallWatch&) = delete;
  StallWatch& operator=(const StallWatch&) = delete;
  bool realtime() const { return realtime_; }
  /// Stalls that ended at or after `since_ns`.
  std::vector<Stall> since(std::int64_t since_ns) const {
    const std::lock_guard lock(mutex_);
    std::vector<Stall> out;
    for (const auto& st : stalls_)
      if (st.end_ns >= since_ns) out.push_back(st);
    return out;
  }
  std::vector<Stall> all() const { return since(0); }

 private:
  void run() {
    std::int64_t last = dds::now_ns();
    while (!stop_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      const std::int64_t now = dds::now_ns();
      if (now - last >= 30'000'000) {
        const std::lock_guard lock(mutex_);
        stalls_.push_back({now, static_cast<double>(now - last) * 1e-6});
      }
      last = now;
    }
  }
  mutable std::mutex mutex_;
  std::vector<Stall> stalls_;
  std::atomic<bool> stop_{false};
  bool realtime_ = false;
  std::thread thread_;
};

struct Node {
  std::unique_ptr<live::Child> child;
  double cpu_last = 0;
  std::vector<double> t_min, rss;
};

}  // namespace

int main(int argc, char** argv) {
  SoakOptions o;
  live::Options opts("armtrack-bench-soak",
                     "A long session through the whole live system: RSS, CPU, store, latency.");
  opts.add("duration", o.duration, "seconds of the session (the target run: 7200)");
  opts.add("interval", o.interval, "seconds between the per-minute lines");
  opts.add("block", o.block, "seconds per latency block");
  opts.add("folder", o.folder, "seconds of the simulated session played on loop");
  opts.add("keep", o.keep, "folder to keep the store and the logs in (default: a temporary one, removed)");
  if (auto st = opts.parse(argc, argv); st != live::ParseStatus::kRun)
    return st == live::ParseStatus::kExitOk ? 0 : 2;
  opts.print_effective();
  live::default_to_loopback_config();
  live::install_stop_handler();
  const fs::path dir = o.keep.empty()
                           ? fs::temp_directory_path() / ("armtrack-soak-" + std::to_string(::getpid()))
                           : fs::path(o.keep);
  fs::create_directories(dir);
  const fs::path sim = dir / "sim", db = dir / "sessions.db";
  const double folder_s = std::min(o.folder, o.duration);
  {
    live::Child s(
        "sim",
        {bin("sim"), "--pattern", "circle", "--duration", std::to_string(folder_s), "-o", sim.string()},
        (dir / "sim.log").string());
    if (s.wait(600s) != 0)
      return std::fprintf(stderr, "bench-soak: armtrack sim failed (%s)\n", (dir / "sim.log").c_str()), 1;
  }
  const std::string patient = "SOAK" + std::to_string(::getpid());
  const std::string laps = std::to_string(static_cast<long long>(std::ceil(o.duration / folder_s)));

  // This receiver: latency and deadline of the fusion node's ArmStates.
  dds::Participant participant;
  dds::Subscriber sub(participant, qos::partition_qos(qos::patient_partition(patient)));
  auto topic = qos::make_topic<armtrack_msg_ArmState>(participant);
  auto reader = qos::make_reader(sub, topic);
  Latencies lat;
  std::vector<dds::Sample<armtrack_msg_ArmState>> got;
  dds::Listener listener([&](dds_entity_t) {
    const std::lock_guard lock(lat.mutex);
    try {
      got.clear();
      while (reader.take(got, 256) > 0) {
        const std::int64_t now = dds::now_ns();
        for (const auto& s : got)
          if (s.info.valid_data)
            lat.us.push_back(static_cast<double>(now - s.data.t_input_source_ns) * 1e-3), ++lat.states;
        got.clear();
      }
    } catch (...) {
    }
  });
  reader.set_listener(listener.get());

  std::vector<std::pair<std::string, Node>> nodes;
  auto start = [&](const std::string& name, const std::vector<std::string>& args) {
    Node n;
    n.child = std::make_unique<live::Child>(name, args, (dir / (name + ".log")).string());
    nodes.emplace_back(name, std::move(n));
  };
  start("recorder", {bin("recorder"), "--patient", patient, "--db", db.string(), "--cache-mib",
                     std::to_string(kRecorderCacheMib)});
  std::this_thread::sleep_for(1500ms);
  start("session", {bin("session"), "start", "--patient", patient, "--subject",
                    (sim / "subject.yaml").string(), "--camera", (sim / "camera.yaml").string()});
  start("fusion", {bin("fusion-node"), "--patients", patient});
  start("imu-feed",
        {bin("live-feed"), "--session", sim.string(), "--patients", patient, "--imu", "--loop", laps});
  start("det-feed",
        {bin("live-feed"), "--session", sim.string(), "--patients", patient, "--detections", "--loop", laps});

  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  std::vector<std::pair<double, double>> blocks;  // p50, p99 per block
  std::vector<double> db_rows, db_bytes;
  std::uint64_t dl_first = 0, dl_seen = 0, dl_in_stall = 0;
  struct Miss {
    double t_s;
    int count;
    bool in_stall;
  };
  std::vector<Miss> miss_log;
  std::int64_t last_poll_ns = dds::now_ns();
  bool armed = false;
  const StallWatch stalls;
  std::printf("%7s", "min");
  for (const auto& [name, n] : nodes) std::printf(" %10s RSS MiB CPU%%", name.c_str());
  std::printf(" %9s %10s %8s %8s\n", "store MiB", "rows", "deadline", "stalls");
  double next_line = o.interval, next_block = o.block;
  while (elapsed() < o.duration && !live::stop_requested()) {
    std::this_thread::sleep_for(200ms);
    const double t = elapsed();
    if (!armed && lat.states > 0) armed = true, dl_first = reader.requested_deadline_missed().total_count;
    if (armed) {
      // A miss is counted when its deadline expires, after the gap: one seen now that follows a stall
      // ended since the poll before (or just before it) is the stall's.
      const std::int64_t now_ns = dds::now_ns();
      const std::uint64_t dl = reader.requested_deadline_missed().total_count - dl_first;
      if (dl > dl_seen) {
        const bool in_stall = !stalls.since(last_poll_ns - 300'000'000).empty();
        if (in_stall) dl_in_stall += dl - dl_seen;
        miss_log.push_back({t, static_cast<int>(dl - dl_seen), in_stall});
      }
      dl_seen = dl;
      last_poll_ns = now_ns;
    }
    if (t >= next_line) {
      std::printf("%7.1f", t / 60);
      for (auto& [name, n] : nodes) {
        const double cpu = n.child->cpu_seconds();
        const double rss = n.child->running() ? rss_mib(n.child->pid()) : NAN;
        std::printf(" %10s %7.1f %4.1f", "", rss, 100.0 * (cpu - n.cpu_last) / o.interval);
        n.cpu_last = cpu;
        n.t_min.push_back(t / 60), n.rss.push_back(rss);
      }
      const std::uint64_t rows = store_rows(db);
      const double mib = file_mib(db) + file_mib(db.string() + "-wal");
      db_rows.push_back(static_cast<double>(rows)), db_bytes.push_back(mib * 1024 * 1024);
      const std::uint64_t dl = armed ? reader.requested_deadline_missed().total_count - dl_first : 0;
      std::printf(" %9.1f %10llu %8llu %8zu\n", mib, static_cast<unsigned long long>(rows),
                  static_cast<unsigned long long>(dl), stalls.all().size());
      std::fflush(stdout);
      next_line += o.interval;
    }
    if (t >= next_block) {
      std::vector<double> v;
      {
        const std::lock_guard lock(lat.mutex);
        v.swap(lat.us);
      }
      blocks.push_back({percentile(v, 0.5), percentile(v, 0.99)});
      std::printf("block %zu (%.0f-%.0f min): %zu arm states, latency p50 %.3f ms p99 %.3f ms\n",
                  blocks.size(), (next_block - o.block) / 60, next_block / 60, v.size(),
                  blocks.back().first * 1e-3, blocks.back().second * 1e-3);
      next_block += o.block;
    }
  }
  const std::uint64_t deadline = armed ? reader.requested_deadline_missed().total_count - dl_first : 0;
  reader.set_listener(nullptr);
  if (blocks.empty()) {  // a run shorter than one block: one block of everything
    const std::lock_guard lock(lat.mutex);
    blocks.push_back({percentile(lat.us, 0.5), percentile(lat.us, 0.99)});
  }
  for (auto it = nodes.rbegin(); it != nodes.rend(); ++it) it->second.child->stop(10s);

  // Figures against the targets.
  bool ok = true;
  const double settle_min = o.duration >= 1800 ? 10.0 : o.duration / 60 / 3;
  std::printf("\nRSS growth after the first %.0f min (target <= 1 MiB/h per node):\n", settle_min);
  for (const auto& [name, n] : nodes) {
    std::vector<double> x, y;
    for (size_t i = 0; i < n.t_min.size(); ++i)
      if (n.t_min[i] >= settle_min && std::isfinite(n.rss[i]))
        x.push_back(n.t_min[i] / 60), y.push_back(n.rss[i]);
    const double slope = fit(x, y).first;
    const bool node = name == "recorder" || name == "fusion" || name == "session";
    std::printf("  %-9s %+7.3f MiB/h over %zu points%s\n", name.c_str(), slope, x.size(),
                node ? (std::isfinite(slope) && slope <= 1.0 ? "" : "  MISSED") : "  (load generator)");
    if (node && !(std::isfinite(slope) && slope <= 1.0)) ok = false;
  }
  // The recorder's RSS includes SQLite's page cache, which fills up to its bound (kRecorderCacheMib)
  // as the store grows: growth until then is the cache, not a leak. Shown beside, for reading.
  {
    const auto& rec = nodes.front().second;
    std::vector<double> x, y;
    for (size_t i = 0; i < rec.t_min.size() && i < db_bytes.size(); ++i)
      if (db_bytes[i] >= kRecorderCacheMib * 1024.0 * 1024 && std::isfinite(rec.rss[i]))
        x.push_back(rec.t_min[i] / 60), y.push_back(rec.rss[i]);
    if (x.size() >= 2)
      std::printf(
          "  (recorder once the store outgrew SQLite's %d MiB page cache: %+.3f MiB/h over %zu points)\n",
          kRecorderCacheMib, fit(x, y).first, x.size());
    else
      std::printf(
          "  (the store never outgrew SQLite's %d MiB page cache: the recorder's growth is that cache "
          "filling)\n",
          kRecorderCacheMib);
  }
  const double ratio = blocks.back().second / blocks.front().second;
  std::printf("latency p99: first block %.3f ms, last %.3f ms: %.2fx (target <= 1.5x)%s\n",
              blocks.front().second * 1e-3, blocks.back().second * 1e-3, ratio,
              ratio <= 1.5 ? "" : "  MISSED");
  ok = ok && ratio <= 1.5;
  std::printf("deadline misses on the arm state: %llu (target 0)%s\n",
              static_cast<unsigned long long>(deadline), deadline == 0 ? "" : "  MISSED");
  {
    const auto all = stalls.all();
    double longest = 0;
    for (const auto& st : all) longest = std::max(longest, st.ms);
    std::printf(
        "  machine stalls of 30 ms or more (a %s thread waking every 1 ms): %zu, longest %.0f ms; "
        "deadline misses right after one: %llu, others: %llu\n",
        stalls.realtime() ? "real-time" : "normal-priority (real-time refused)", all.size(), longest,
        static_cast<unsigned long long>(std::min(dl_in_stall, deadline)),
        static_cast<unsigned long long>(deadline - std::min(dl_in_stall, deadline)));
    std::printf("  when (s into the run; * right after a stall):");
    for (std::size_t i = 0; i < miss_log.size() && i < 40; ++i)
      std::printf(" %.0fs x%d%s", miss_log[i].t_s, miss_log[i].count, miss_log[i].in_stall ? "*" : "");
    std::printf("%s\n", miss_log.size() > 40 ? " ..." : "");
  }
  ok = ok && deadline == 0;
  const auto [bytes_per_row, r2] = fit(db_rows, db_bytes);
  std::printf(
      "store: %.1f bytes per sample (fit of size over rows, r^2 %.5f; target: linear, r^2 >= 0.99)%s\n",
      bytes_per_row, r2, r2 >= 0.99 ? "" : "  MISSED");
  ok = ok && r2 >= 0.99;
  if (o.keep.empty()) fs::remove_all(dir);
  std::printf("%s\n", ok ? "all targets met" : "targets missed");
  return ok ? 0 : 1;
}
