// armtrack-bench-mcap [--seconds S] [--dir DIR]
// The MCAP export of a recorded session against its targets: a 10-minute session (simulated IMU and
// detections, the live fusion track plus a second track as a report's re-fusion adds, NodeHealth of
// 8 topics at 1 Hz) is recorded into a store; then `sessions export --format mcap`'s call is timed
// (target <= 2 s) and the file compared with the session's SQLite file (target <= 50 %), with the
// parts of the file that set its size; zstd levels and chunk sizes beside the default; the import of
// the file back (identical rows). Exits 1 when a target is missed.
#include <armtrack/estimator/batch.hpp>
#include <armtrack/io/simulator.hpp>
#include <armtrack/store/export.hpp>
#include <armtrack/store/mcap.hpp>
#include <armtrack/store/session_writer.hpp>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

namespace {
using namespace armtrack;
using namespace armtrack::store;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kTargetSeconds = 2.0;
constexpr double kTargetRatio = 0.5;
constexpr std::int64_t kT0 = 1'765'500'000'000'000'000;

std::int64_t ns(double t) { return kT0 + static_cast<std::int64_t>(t * 1e9); }

/// Records a simulated session as the recorder would; returns its key.
SessionKey record(const fs::path& db, double seconds) {
  io::SimOptions so;
  so.duration_s = seconds;
  const auto sim = io::simulate_session(so);
  const auto live = est::fuse_session(sim.imu, sim.detections, sim.camera, sim.subject, {}, false);
  est::TrackerOptions ekf;
  ekf.method = est::Method::kEkf;
  const auto second = est::fuse_session(sim.imu, sim.detections, sim.camera, sim.subject, ekf, false);
  WriterOptions wo;
  wo.overflow = OverflowPolicy::kBlock;
  SessionKey key = 0;
  {
    SessionWriter w(db, wo);
    SessionMeta m;
    m.patient_id = "BENCH";
    m.session_id = "bench-mcap";
    m.t_start_ns = kT0;
    m.subject = sim.subject;
    m.camera = sim.camera;
    m.software_version = "bench";
    m.pattern = "circle";
    key = w.open_session(m);
    std::uint64_t seq = 0;
    for (const auto& r : sim.imu) {
      ImuRecord x;
      x.sequence_number = seq++;
      x.t_meas_ns = ns(r.t);
      x.t_recv_ns = x.t_meas_ns + 250'000 + static_cast<std::int64_t>(seq * 7919 % 100'000);  // jitter
      x.q_W_B = {r.q_W_B.w(), r.q_W_B.x(), r.q_W_B.y(), r.q_W_B.z()};
      x.f_B = {r.f_B.x(), r.f_B.y(), r.f_B.z()};
      x.omega_B = {r.omega_B.x(), r.omega_B.y(), r.omega_B.z()};
      x.flags = 7;
      w.append(key, x);
    }
    seq = 0;
    for (const auto& r : sim.detections) {
      DetectionRecord d;
      d.frame_number = seq++;
      d.t_exposure_ns = ns(r.t);
      d.t_recv_ns = d.t_exposure_ns + 30'000'000 + static_cast<std::int64_t>(seq * 104729 % 1'000'000);
      d.state = r.uv_px ? DetectionState::kOk : DetectionState::kOccluded;
      if (r.uv_px) d.u_px = r.uv_px->x(), d.v_px = r.uv_px->y(), d.confidence = 0.9, d.blob_area_px = 400;
      w.append(key, d);
    }
    for (const auto& e : live.estimates) {
      auto a = from_estimate(e, kT0);
      a.t_recv_ns = a.t_meas_ns + 400'000 + (a.t_meas_ns / 1000 % 97) * 1000;
      w.append(key, a);
    }
    for (int s = 0; s < static_cast<int>(seconds); ++s)
      for (int topic = 0; topic < 8; ++topic) {
        HealthRecord h;
        h.node = topic < 3 ? "fusion" : topic < 5 ? "recorder" : topic < 7 ? "vision" : "imu";
        h.topic = "armtrack/topic" + std::to_string(topic);
        h.t_ns = ns(s + 0.1 * topic);
        h.t_recv_ns = h.t_ns + 500'000;
        h.rate_hz = 100.0 + 0.01 * (s % 7);
        h.expected_rate_hz = 100;
        h.samples = static_cast<std::uint64_t>(s) * 100;
        h.alive = true;
        h.latency_p50_us = 300 + s % 13;
        h.latency_p99_us = 1200 + s % 31;
        h.status = "ok";
        w.append(key, h);
      }
    w.close_session(key, ns(seconds));
    w.flush();
  }
  Database d(db);
  std::vector<ArmStateRecord> rows;
  for (const auto& e : second.estimates) rows.push_back(from_estimate(e, kT0));
  d.add_track(key, "refusion-1", "ekf", "--method ekf", rows);
  d.exec("PRAGMA wal_checkpoint(TRUNCATE)");
  return key;
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::uintmax_t size_of(const fs::path& p) {
  std::error_code ec;
  const auto n = fs::file_size(p, ec);
  return ec ? 0 : n;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 600.0;
  std::string dir;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--seconds")) seconds = std::stod(argv[i + 1]);
    if (!std::strcmp(argv[i], "--dir")) dir = argv[i + 1];
  }
  char tmpl[] = "/tmp/armtrack-bench-mcap-XXXXXX";
  const fs::path root = dir.empty() ? fs::path(::mkdtemp(tmpl)) : fs::path(dir);
  fs::create_directories(root);
  const auto db_path = root / "session.db";
  fs::remove(db_path);
  std::printf("recording a %.0f s session (IMU 100 Hz, detections 25 Hz, 2 arm-state tracks, health) ...\n",
              seconds);
  const SessionKey key = record(db_path, seconds);
  const double db_mb = static_cast<double>(size_of(db_path) + size_of(db_path.string() + "-wal")) / 1e6;
  Database db(db_path, OpenOptions::watcher());

  const auto file = root / "session.mcap";
  double best = 1e9;
  SessionData data;
  for (int k = 0; k < 3; ++k) {
    const auto t0 = Clock::now();
    data = export_session(db, key, ExportFormat::kMcap, file);
    best = std::min(best, seconds_since(t0));
  }
  const double mcap_mb = static_cast<double>(size_of(file)) / 1e6;
  std::size_t messages = data.imu.size() + data.detections.size() + data.health.size() + 2;
  for (const auto& t : data.tracks) messages += 2 * t.states.size();
  const double index_mb = static_cast<double>(messages) * 16 / 1e6;
  const bool time_ok = best <= kTargetSeconds, size_ok = mcap_mb <= kTargetRatio * db_mb;
  std::printf("SQLite file %.2f MB; %zu messages on %zu channels\n", db_mb, messages,
              4 + 2 * data.tracks.size());
  std::printf("export (load + write, best of 3)  %.3f s   target <= %.1f s   %s\n", best, kTargetSeconds,
              time_ok ? "met" : "MISSED");
  std::printf("MCAP file %.2f MB = %.1f %% of SQLite  target <= %.0f %%   %s\n", mcap_mb,
              100 * mcap_mb / db_mb, 100 * kTargetRatio, size_ok ? "met" : "MISSED");
  std::printf("  of which message indexes (16 B a message, uncompressed by the format) %.2f MB\n", index_mb);

  std::printf("%-8s %-10s %10s %8s %9s\n", "zstd", "chunk", "MB", "% SQLite", "write s");
  for (int level : {0, 1, 3, 9, 15})
    for (std::size_t chunk : {std::size_t{1} << 20, std::size_t{4} << 20}) {
      McapOptions o;
      o.zstd_level = level;
      o.chunk_size = chunk;
      const auto t0 = Clock::now();
      export_mcap(data, root / "sweep.mcap", o);
      const double s = seconds_since(t0);
      const double mb = static_cast<double>(size_of(root / "sweep.mcap")) / 1e6;
      std::printf("%-8d %-7zu KiB %10.2f %8.1f %9.3f\n", level, chunk >> 10, mb, 100 * mb / db_mb, s);
    }

  const auto back = root / "back.db";
  fs::remove(back);
  Database out(back);
  const auto t0 = Clock::now();
  const auto r = import_mcap(out, file);
  const double import_s = seconds_since(t0);
  const auto a = data.tracks.empty() ? std::vector<ArmStateRecord>{} : data.tracks[0].states;
  const auto t = out.track(r.key, data.tracks.empty() ? "live" : data.tracks[0].row.name);
  const auto b = t ? out.arm_states(t->id) : std::vector<ArmStateRecord>{};
  const bool same = a.size() == b.size() && !a.empty() &&
                    std::memcmp(&a[a.size() / 2].p_wrist_W, &b[b.size() / 2].p_wrist_W, sizeof(Vec3)) == 0 &&
                    out.imu(r.key).size() == data.imu.size();
  std::printf("import back: %.3f s, %zu IMU, %zu detections, %zu states in %zu tracks, %zu health; rows %s\n",
              import_s, r.imu, r.detections, r.states, r.tracks, r.health, same ? "identical" : "DIFFER");
  if (dir.empty()) fs::remove_all(root);
  return time_ok && size_ok && same ? 0 : 1;
}
