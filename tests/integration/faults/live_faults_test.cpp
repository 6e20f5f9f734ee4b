// Faults of the live system, as real processes on loopback DDS:
//  - a rogue participant publishes garbage IMU samples into a patient's partition beside the good
//    stream: the fusion node rejects them (counted in its NodeHealth, which the recorder stores), the
//    recorder refuses them (counted by reason in its log), and every good sample is stored;
//  - the fusion node is killed (SIGKILL) mid-session and started again: it picks the session up from
//    the durable SessionInfo and the live streams, and `armtrack monitor` shows the gap (the arm
//    state's deadline missed, its old writer no longer alive) and the new writer.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "fault_rig.hpp"

using namespace armtrack;
using namespace armtrack::faults;

namespace {

std::string patient_code(const char* what) { return std::string("FL") + what + std::to_string(::getpid()); }

unsigned long long published_by(const fs::path& feed_log) {
  const std::string s = read_file(feed_log);
  const auto at = s.find("armtrack-live-feed: ");
  unsigned long long n = 0;
  if (at == std::string::npos || std::sscanf(s.c_str() + at, "armtrack-live-feed: %llu", &n) != 1) return 0;
  return n;
}

}  // namespace

TEST(LiveFaultsRecorded,
     rogue_participant_is_rejected_by_fusion_refused_by_recorder_and_no_good_sample_is_lost) {
  TempDir dir("rogue");
  const auto sim = simulate(dir.path, 12);
  const auto db = dir.path / "sessions.db";
  const std::string patient = patient_code("rogue");
  RecordedSession rec(dir.path, sim, db, patient);
  auto fusion = logged({exe("fusion-node"), "--patients", patient}, dir.path / "fusion.log");
  std::this_thread::sleep_for(3s);
  auto rogue = logged(rec.feed("--malformed"), dir.path / "rogue.log");
  ASSERT_EQ(rogue->wait(60s), 0) << read_file(dir.path / "rogue.log");
  fusion->signal(SIGINT);
  EXPECT_EQ(fusion->wait(10s), 0);
  ASSERT_TRUE(rec.finish()) << read_file(rec.recorder_log);
  const std::string log = read_file(rec.recorder_log);
  std::printf("rogue: %srecorder:\n%s", read_file(dir.path / "rogue.log").c_str(), log.c_str());

  const auto closed = wait_closed(db, patient, 5s);
  ASSERT_TRUE(closed);
  store::Database d(db, store::OpenOptions::watcher());
  const auto imu = d.imu(closed->key);
  const auto good = published_by(dir.path / "imu-feed.log");
  EXPECT_EQ(imu.size(), good) << "every good IMU sample stored, no rogue one";
  for (const auto& r : imu) {
    ASSERT_EQ(r.sensor_id, 0u) << "a sample of another sensor was stored";
    ASSERT_TRUE(std::isfinite(r.f_B[1])) << "a non-finite sample was stored";
  }
  for (const char* reason : {"not finite", "wrong sensor", "out of order", "from the future"})
    EXPECT_NE(log.find(reason), std::string::npos) << "the recorder did not count '" << reason << "'";
  // The fusion node's own count, as its NodeHealth said it (stored by the recorder).
  std::uint64_t rejected = 0;
  for (const auto& h : d.health(closed->key))
    if (h.node == "fusion" && h.topic == "armtrack/imu") rejected = std::max(rejected, h.samples_rejected);
  EXPECT_GT(rejected, 100u) << "the fusion node's NodeHealth samples_rejected";
  std::printf("stored %zu of %llu good IMU samples; fusion rejected %llu rogue ones\n", imu.size(), good,
              static_cast<unsigned long long>(rejected));
}

TEST(LiveFaultsRecorded,
     fusion_node_killed_and_restarted_picks_the_session_up_and_the_monitor_shows_the_gap) {
  TempDir dir("kill");
  const bool keep = std::getenv("FAULTS_KEEP") != nullptr;
  const auto sim = simulate(dir.path, 20);
  const std::string patient = patient_code("kill");
  auto monitor =
      logged({exe("monitor"), "--patient", patient, "--json", "--interval", "1", "--duration", "18"},
             dir.path / "monitor.log");
  RecordedSession rec(dir.path, sim, dir.path / "sessions.db", patient);
  auto fusion = logged({exe("fusion-node"), "--patients", patient}, dir.path / "fusion-1.log");
  std::this_thread::sleep_for(5s);
  fusion->signal(SIGKILL);
  fusion->wait(5s);
  std::this_thread::sleep_for(3s);
  fusion = logged({exe("fusion-node"), "--patients", patient}, dir.path / "fusion-2.log");
  ASSERT_EQ(monitor->wait(60s), 0) << read_file(dir.path / "monitor.log");
  fusion->signal(SIGINT);
  EXPECT_EQ(fusion->wait(10s), 0);
  ASSERT_TRUE(rec.finish());

  if (keep)
    fs::copy_file(dir.path / "monitor.log", "/tmp/monitor-kill.log", fs::copy_options::overwrite_existing);
  // The monitor's reports, one JSON object a second.
  std::istringstream lines(read_file(dir.path / "monitor.log"));
  std::string line;
  int report = 0, gap_at = -1, back_at = -1;
  std::uint64_t missed = 0;
  for (; std::getline(lines, line); ++report) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded()) continue;
    for (const auto& t : j["topics"])
      if (t["topic"] == "armtrack/arm_state" && (t["deadline_missed"].get<std::uint64_t>() > missed)) {
        missed = t["deadline_missed"];
        if (gap_at < 0) gap_at = report;
      }
    // After the restart: the killed node's writer is listed as gone, the new one publishes.
    int publishing = 0, gone = 0;
    for (const auto& w : j["writers"])
      if (w["topic"] == "arm_state") {
        if (w["gone"].get<bool>())
          ++gone;
        else if (w["rate_hz"].get<double>() > 50)
          ++publishing;
      }
    if (gap_at >= 0 && report > gap_at && publishing > 0 && gone > 0 && back_at < 0) back_at = report;
  }
  std::printf(
      "monitor: arm state deadline missed %llu times from report %d, a writer at full rate again from report "
      "%d\n",
      static_cast<unsigned long long>(missed), gap_at, back_at);
  EXPECT_GE(gap_at, 0) << "the monitor did not show the gap";
  EXPECT_GT(back_at, gap_at) << "the monitor did not show the restarted fusion node";
  // The restarted node found the session by itself (SessionInfo is durable).
  EXPECT_NE(read_file(dir.path / "fusion-2.log").find(patient), std::string::npos);
}

// The home machine's wall clock steps back 2 s mid-session (an NTP step), for every process at
// once: libfaketime (Debian's faketime) shifts CLOCK_REALTIME of each of them, read from one file.
// The IMU and detection feeds stamp with that clock as sensor nodes do. The fusion node and the
// recorder notice the step, keep every sample after it (no 'out of order' for 2 s), the estimator's
// time keeps running (arm states go on at full rate, fused), and both say what happened.
TEST(LiveFaultsRecorded, wall_clock_stepping_back_2_s_loses_nothing_and_is_said) {
  const char* faketime = "/usr/lib/x86_64-linux-gnu/faketime/libfaketimeMT.so.1";
  if (!fs::exists(faketime)) GTEST_SKIP() << "libfaketime (Debian package faketime) is not installed";
  TempDir dir("clock");
  const auto sim = simulate(dir.path, 14);
  const auto clock_file = dir.path / "clock";
  std::ofstream(clock_file) << "+0\n";
  // The session opener runs on the true clock: only its start time matters.
  const std::string env = std::string("LD_PRELOAD=") + faketime +
                          " FAKETIME_TIMESTAMP_FILE=" + clock_file.string() +
                          " FAKETIME_NO_CACHE=1 FAKETIME_DONT_FAKE_MONOTONIC=1";
  const auto db = dir.path / "sessions.db";
  const std::string patient = patient_code("clock");
  std::unique_ptr<RecordedSession> rec;
  std::unique_ptr<Process> fusion;
  {
    auto r = std::make_unique<RecordedSession>(dir.path, sim, db, patient, std::vector<std::string>{},
                                               "--stamp-now", env);
    rec = std::move(r);
  }
  fusion = logged({exe("fusion-node"), "--patients", patient}, dir.path / "fusion.log", env);
  std::this_thread::sleep_for(6s);
  std::ofstream(clock_file) << "-2\n";  // every process's wall clock: 2 s back, now
  std::printf("wall clock stepped back 2 s\n");
  ASSERT_TRUE(rec->finish()) << read_file(rec->recorder_log);
  fusion->signal(SIGINT);
  EXPECT_EQ(fusion->wait(10s), 0);
  const std::string fusion_log = read_file(dir.path / "fusion.log"), rec_log = read_file(rec->recorder_log);
  std::printf("fusion:\n%srecorder:\n%s", fusion_log.c_str(), rec_log.c_str());
  // Both say the step, measured as the jump of their clock between two samples: 2 s less a few ms.
  for (const std::string* log : {&fusion_log, &rec_log}) {
    const auto at = log->find("wall clock stepped back ");
    double step = 0;
    ASSERT_NE(at, std::string::npos) << *log;
    ASSERT_EQ(std::sscanf(log->c_str() + at, "wall clock stepped back %lf", &step), 1);
    EXPECT_NEAR(step, 2.0, 0.05);
  }

  const auto closed = wait_closed(db, patient, 5s);
  ASSERT_TRUE(closed);
  EXPECT_GT(closed->meta.t_end_ns, closed->meta.t_start_ns);
  store::Database d(db, store::OpenOptions::watcher());
  const auto imu = d.imu(closed->key);
  const auto published = published_by(dir.path / "imu-feed.log");
  EXPECT_EQ(imu.size(), published) << "IMU samples lost around the step";
  const auto track = d.track(closed->key, "live");
  ASSERT_TRUE(track);
  const auto states = d.arm_states(track->id);
  EXPECT_GE(states.size() + 150, imu.size()) << "arm states stopped around the step (first fix aside)";
  // Rows are ordered by time: the 2 s after the step sort among the 2 s before. In arrival (sequence)
  // order they are whole: consecutive arm state sequence numbers, no gap, no repeat.
  std::vector<std::uint64_t> seq;
  for (const auto& s : states) seq.push_back(s.sequence_number);
  std::sort(seq.begin(), seq.end());
  for (std::size_t i = 1; i < seq.size(); ++i) ASSERT_EQ(seq[i], seq[i - 1] + 1) << "arm state sequence gap";
  std::uint64_t rejected = 0;
  std::string status;
  for (const auto& h : d.health(closed->key))
    if (h.node == "fusion" && h.topic == "armtrack/imu")
      rejected = std::max(rejected, h.samples_rejected), status = h.status;
  EXPECT_LE(rejected, 2u) << "samples rejected around the step: " << status;
  EXPECT_NE(status.find("wall clock stepped back"), std::string::npos) << status;
  std::printf(
      "%zu IMU samples stored of %llu published, %zu arm states, fusion rejected %llu; NodeHealth: %s\n",
      imu.size(), published, states.size(), static_cast<unsigned long long>(rejected), status.c_str());
}
