// Record -> store -> playback, each node its own process on loopback DDS:
//  1. a live session (session opener, IMU and detection feeds of a simulated folder, fusion node) is
//     recorded by armtrack-recorder: every IMU sample and detection the feeds published is in the
//     store, with the live arm-state track, and the session is closed as complete;
//     (and an opener killed with SIGKILL closes its session too: its writers left);
//  2. armtrack playback republishes it into playback.PATIENT, where a fusion node started with
//     --playback recomputes the arm states: they equal the live ones (same inputs, same order).
//  Both tracks (issue #16): the fixed-lag one, published on armtrack/arm_state_lagged, is recorded as
//  the store track "lagged" with its lag in the settings, is closer to the truth than the causal one,
//  and the playback's fusion node recomputes it too.
#include <gtest/gtest.h>
#include <armtrack/dds/waitset.hpp>
#include <armtrack/io/session_folder.hpp>
#include <armtrack/qos/topics.hpp>
#include <armtrack/store/database.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "common/process.hpp"

using namespace armtrack;
using namespace std::chrono_literals;
using armtrack::testing::Process;
namespace fs = std::filesystem;

namespace {

std::string exe(const std::string& name) { return armtrack::testing::bin_dir() + "/armtrack-" + name; }

/// The store's view of the one session in `db`, polled until `pred` holds (or 10 s pass).
std::optional<store::SessionRow> wait_session(const fs::path& db,
                                              const std::function<bool(const store::SessionRow&)>& pred) {
  const auto end = std::chrono::steady_clock::now() + 10s;
  std::optional<store::SessionRow> last;
  while (std::chrono::steady_clock::now() < end) {
    try {
      store::Database d(db, store::OpenOptions::watcher());
      const auto rows = d.list_sessions();
      if (rows.size() == 1) {
        last = rows.front();
        if (pred(*last)) return last;
      }
    } catch (const std::exception&) {
      // not created yet
    }
    std::this_thread::sleep_for(100ms);
  }
  return last;
}

/// The ArmStates a fusion node publishes in `partition` on `stream`'s topic, by measurement time.
class ArmStates {
 public:
  explicit ArmStates(const std::string& partition, qos::Stream stream = qos::Stream::kArmState)
      : sub_(p_, qos::partition_qos(partition)),
        topic_(qos::make_topic<armtrack_msg_ArmState>(p_, stream)),
        reader_(qos::make_reader(sub_, topic_, stream)) {}
  void poll_for(std::chrono::milliseconds d) {
    const auto end = std::chrono::steady_clock::now() + d;
    while (std::chrono::steady_clock::now() < end) {
      buf_.clear();
      reader_.take(buf_, 256);
      for (const auto& s : buf_)
        if (s.info.valid_data) got[s.data.t_meas_ns] = s.data;
      if (buf_.empty()) std::this_thread::sleep_for(5ms);
    }
  }
  std::map<int64_t, armtrack_msg_ArmState> got;

 private:
  dds::Participant p_;
  dds::Subscriber sub_;
  dds::Topic<armtrack_msg_ArmState> topic_;
  dds::Reader<armtrack_msg_ArmState> reader_;
  std::vector<dds::Sample<armtrack_msg_ArmState>> buf_;
};

double distance_cm(const store::Vec3& a, const armtrack_msg_Vec3& b) {
  return 100.0 *
         std::sqrt((a[0] - b.x) * (a[0] - b.x) + (a[1] - b.y) * (a[1] - b.y) + (a[2] - b.z) * (a[2] - b.z));
}

/// Wrist RMSE (cm) of recorded states against the folder's truth after its first second: the store's
/// times are the folder's shifted by t0_ns (the first IMU sample's recorded time minus its folder time).
double wrist_rmse_cm(const std::vector<store::ArmStateRecord>& states, const io::SessionFolder& folder,
                     int64_t t0_ns) {
  double sum2 = 0.0;
  long n = 0;
  for (const auto& s : states) {
    const double t = static_cast<double>(s.t_meas_ns - t0_ns) * 1e-9;
    const auto it = std::lower_bound(folder.truth.begin(), folder.truth.end(), t - 1e-6,
                                     [](const est::TruthSample& a, double v) { return a.t < v; });
    if (t < 1.0 || it == folder.truth.end() || std::abs(it->t - t) > 1e-5) continue;
    const auto& w = it->p_wrist_W;
    sum2 += (s.p_wrist_W[0] - w.x()) * (s.p_wrist_W[0] - w.x()) +
            (s.p_wrist_W[1] - w.y()) * (s.p_wrist_W[1] - w.y()) +
            (s.p_wrist_W[2] - w.z()) * (s.p_wrist_W[2] - w.z());
    ++n;
  }
  EXPECT_GT(n, 300) << "states matched to the truth";
  return n > 0 ? 100.0 * std::sqrt(sum2 / static_cast<double>(n)) : 1e9;
}

}  // namespace

namespace {

/// ARGV run through the shell with its stderr into LOG.
std::vector<std::string> logged(const std::vector<std::string>& argv, const fs::path& log) {
  std::string cmd = "exec";
  for (const auto& a : argv) cmd += " '" + a + "'";
  return {"/bin/sh", "-c", cmd + " 2>'" + log.string() + "'"};
}

/// The count from a live-feed log's last line, "armtrack-live-feed: N samples published ...".
std::size_t published(const fs::path& log) {
  std::ifstream f(log);
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto at = text.rfind("armtrack-live-feed: ");
  unsigned long long n = 0;
  if (at == std::string::npos || std::sscanf(text.c_str() + at, "armtrack-live-feed: %llu", &n) != 1)
    ADD_FAILURE() << "no published count in " << log << ":\n" << text;
  return static_cast<std::size_t>(n);
}

}  // namespace

TEST(RecordPlayback, live_session_is_recorded_whole_and_its_playback_fuses_to_the_same_states) {
  const fs::path dir = "/tmp/armtrack-recplay-test-" + std::to_string(::getpid());
  fs::remove_all(dir);
  {
    Process sim({exe("sim"), "--pattern", "circle", "--duration", "8", "-o", dir.string()});
    ASSERT_EQ(sim.wait(120s), 0) << "armtrack-sim failed";
  }
  const io::SessionFolder folder = io::read_session_folder(dir.string());
  const fs::path db = dir / "sessions.db";
  const std::string patient = "RP" + std::to_string(::getpid());

  // 1. Live, recorded.
  Process recorder({exe("recorder"), "--patient", patient, "--db", db.string()});
  std::this_thread::sleep_for(1500ms);  // its readers matched before anything is published
  {
    Process opener({exe("session"), "start", "--patient", patient, "--subject",
                    (dir / "subject.yaml").string(), "--camera", (dir / "camera.yaml").string()});
    Process fusion({exe("fusion-node"), "--patients", patient});
    // The feeds' logs say how many samples they published: a feed stalled over 50 ms by a loaded
    // machine skips what is long past, and the recorder must store what was published.
    Process imu(logged({exe("live-feed"), "--session", dir.string(), "--patients", patient, "--imu"},
                       dir / "imu-feed.log"));
    Process vision(
        logged({exe("live-feed"), "--session", dir.string(), "--patients", patient, "--detections"},
               dir / "det-feed.log"));
    ASSERT_EQ(imu.wait(60s), 0) << "the IMU feed failed";
    ASSERT_EQ(vision.wait(10s), 0) << "the detection feed failed";
    std::this_thread::sleep_for(500ms);  // the last states reach the recorder
    fusion.signal(SIGINT);
    EXPECT_EQ(fusion.wait(10s), 0);
    opener.signal(SIGINT);  // publishes the session CLOSED
    EXPECT_EQ(opener.wait(10s), 0);
  }
  const auto closed =
      wait_session(db, [](const store::SessionRow& r) { return r.status != store::SessionStatus::kOpen; });
  recorder.signal(SIGINT);
  ASSERT_EQ(recorder.wait(20s), 0) << "the recorder did not stop cleanly";
  ASSERT_TRUE(closed.has_value()) << "no session in " << db;
  EXPECT_EQ(closed->status, store::SessionStatus::kComplete);
  EXPECT_EQ(closed->meta.patient_id, patient);

  store::OpenOptions ro;
  ro.create = false;
  ro.read_only = true;
  const store::Database d(db, ro);
  const auto imu = d.imu(closed->key);
  const auto det = d.detections(closed->key);
  // Every sample the feeds published (reliable QoS, a recorder that keeps up): nothing lost.
  const auto imu_published = published(dir / "imu-feed.log");
  const auto det_published = published(dir / "det-feed.log");
  EXPECT_EQ(imu.size(), imu_published);
  EXPECT_EQ(det.size(), det_published);
  EXPECT_GE(imu_published, folder.imu.size() * 95 / 100) << "the IMU feed skipped most of the session";
  EXPECT_GE(det_published, folder.detections.size() * 95 / 100) << "the detection feed skipped most of it";
  for (size_t i = 1; i < imu.size(); ++i)
    ASSERT_GT(imu[i].t_meas_ns, imu[i - 1].t_meas_ns) << "IMU row " << i;
  // Measurement times kept: the spacing of imu.csv, to the nanosecond of the feed's rounding.
  if (imu.size() == folder.imu.size())
    for (size_t i = 1; i < imu.size(); i += 97) {
      const double dt_rec = static_cast<double>(imu[i].t_meas_ns - imu[0].t_meas_ns) * 1e-9;
      EXPECT_NEAR(dt_rec, folder.imu[i].t - folder.imu[0].t, 2e-9) << "IMU row " << i;
    }
  const auto live_track = d.track(closed->key, "live");
  ASSERT_TRUE(live_track.has_value()) << "no live arm-state track";
  const auto live = d.arm_states(live_track->id);
  EXPECT_GE(live.size(), imu.size() * 95 / 100) << "one arm state per IMU sample";
  // The fixed-lag track: one state per IMU sample but the last L (the fusion node stopped first).
  const auto lagged_track = d.track(closed->key, "lagged");
  ASSERT_TRUE(lagged_track.has_value()) << "no lagged arm-state track";
  EXPECT_EQ(lagged_track->settings, "lag_s=0.500");
  const auto lagged = d.arm_states(lagged_track->id);
  EXPECT_GE(lagged.size(), imu.size() * 85 / 100) << "one lagged state per IMU sample";
  if (!imu.empty() && !folder.imu.empty()) {
    const int64_t t0_ns = imu[0].t_meas_ns - static_cast<int64_t>(std::llround(folder.imu[0].t * 1e9));
    const double e_live = wrist_rmse_cm(live, folder, t0_ns), e_lagged = wrist_rmse_cm(lagged, folder, t0_ns);
    std::printf("recorded wrist RMSE: live %.2f cm, lagged %.2f cm\n", e_live, e_lagged);
    EXPECT_LT(e_lagged, e_live);
  }

  // 2. Playback into a fusion node on the playback partition.
  ArmStates replayed(qos::playback_partition(patient));
  ArmStates replayed_lagged(qos::playback_partition(patient), qos::Stream::kArmStateLagged);
  Process fusion2({exe("fusion-node"), "--playback", "--patients", patient});
  std::this_thread::sleep_for(1500ms);
  Process playback({exe("playback"), db.string(), "--session", closed->meta.session_id});
  const auto end = std::chrono::steady_clock::now() + 60s;
  int rc = -1;
  while (rc == -1 && std::chrono::steady_clock::now() < end) {
    replayed.poll_for(50ms);
    replayed_lagged.poll_for(50ms);
    rc = playback.wait(0ms);
  }
  ASSERT_EQ(rc, 0) << "armtrack playback failed or took over 60 s";
  replayed.poll_for(500ms);
  replayed_lagged.poll_for(500ms);
  fusion2.signal(SIGINT);
  EXPECT_EQ(fusion2.wait(10s), 0);

  std::vector<double> diff_cm;
  size_t flagged = 0;
  for (const auto& s : live) {
    const auto it = replayed.got.find(s.t_meas_ns);
    if (it == replayed.got.end()) continue;
    diff_cm.push_back(distance_cm(s.p_wrist_W, it->second.p_wrist_W));
    flagged += (it->second.flags & armtrack_msg_ARM_PLAYBACK) != 0 ? 1 : 0;
  }
  ASSERT_GE(diff_cm.size(), live.size() * 95 / 100) << "the playback's states cover the live ones";
  EXPECT_EQ(flagged, diff_cm.size()) << "states computed on a playback are flagged ARM_PLAYBACK";
  std::sort(diff_cm.begin(), diff_cm.end());
  const double median = diff_cm[diff_cm.size() / 2], p95 = diff_cm[diff_cm.size() * 95 / 100];
  std::printf("playback vs live wrist: %zu states, median %.4f cm, p95 %.4f cm, max %.4f cm\n",
              diff_cm.size(), median, p95, diff_cm.back());
  // Same inputs in the same order: the same states, up to which IMU samples a detection arrived
  // before (scheduling on a loaded machine).
  EXPECT_LT(median, 0.05);
  EXPECT_LT(p95, 1.0);

  // The playback's lagged track: the recorded one again, each state TRACK_LAGGED with its lag.
  std::vector<double> lagged_cm;
  for (const auto& s : lagged) {
    const auto it = replayed_lagged.got.find(s.t_meas_ns);
    if (it == replayed_lagged.got.end()) continue;
    lagged_cm.push_back(distance_cm(s.p_wrist_W, it->second.p_wrist_W));
    EXPECT_EQ(it->second.track, armtrack_msg_TRACK_LAGGED);
    EXPECT_DOUBLE_EQ(it->second.lag_s, 0.5);
  }
  ASSERT_GE(lagged_cm.size(), lagged.size() * 90 / 100) << "the playback's lagged states cover the live ones";
  std::sort(lagged_cm.begin(), lagged_cm.end());
  std::printf("playback vs live lagged wrist: %zu states, median %.4f cm, max %.4f cm\n", lagged_cm.size(),
              lagged_cm[lagged_cm.size() / 2], lagged_cm.back());
  // Not to the micrometre as the causal track: a detection arriving one IMU sample earlier or later
  // changes which solve first sees it, and at an undecided root that can tip the decision.
  EXPECT_LT(lagged_cm[lagged_cm.size() / 2], 0.5);
  fs::remove_all(dir);
}

TEST(RecordPlayback, session_whose_opener_is_killed_is_closed_when_its_writers_leave) {
  const fs::path dir = "/tmp/armtrack-recplay-kill-" + std::to_string(::getpid());
  fs::remove_all(dir);
  {
    Process sim({exe("sim"), "--pattern", "reach", "--duration", "1", "-o", dir.string()});
    ASSERT_EQ(sim.wait(120s), 0) << "armtrack-sim failed";
  }
  const fs::path db = dir / "sessions.db";
  const std::string patient = "RK" + std::to_string(::getpid());
  Process recorder({exe("recorder"), "--patient", patient, "--db", db.string()});
  std::this_thread::sleep_for(1500ms);
  Process opener({exe("session"), "start", "--patient", patient, "--subject", (dir / "subject.yaml").string(),
                  "--camera", (dir / "camera.yaml").string()});
  const auto open = wait_session(db, [](const store::SessionRow&) { return true; });
  ASSERT_TRUE(open.has_value()) << "the recorder never opened the session";
  EXPECT_EQ(open->status, store::SessionStatus::kOpen);
  opener.signal(SIGKILL);  // no SESSION_CLOSED: only its writer's liveliness lease (2 s) ends it
  opener.wait(5s);
  const auto closed =
      wait_session(db, [](const store::SessionRow& r) { return r.status != store::SessionStatus::kOpen; });
  recorder.signal(SIGINT);
  ASSERT_EQ(recorder.wait(20s), 0);
  ASSERT_TRUE(closed.has_value());
  EXPECT_EQ(closed->status, store::SessionStatus::kComplete) << "closed by the recorder when the writer left";
  EXPECT_GT(closed->meta.t_end_ns, closed->meta.t_start_ns);
  fs::remove_all(dir);
}
