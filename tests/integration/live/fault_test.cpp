// Kill the vision input mid-session: inertial-only within the liveliness lease, fused again soon after
// its restart. Kill and restart the fusion node: it resumes from SessionInfo. A publisher of malformed
// samples beside a good stream: the good stream's tracking is undisturbed, the bad ones counted.
#include <gtest/gtest.h>
#include <armtrack/dds/clock.hpp>
#include <armtrack/dds/waitset.hpp>
#include <armtrack/qos/topics.hpp>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <thread>

#include "common/process.hpp"

using namespace armtrack;
using namespace std::chrono_literals;
using armtrack::testing::Process;
using Clock = std::chrono::steady_clock;

namespace {

// ARMTRACK_BIN_DIR from the test environment, else the build's bin directory (gtest_discover_tests
// passes only the first variable of the shared test environment list at the moment).
std::string exe(const std::string& name) {
  const char* d = std::getenv("ARMTRACK_BIN_DIR");
  return std::string(d ? d : ARMTRACK_LIVE_BIN_DIR) + "/armtrack-" + name;
}

/// One simulated 60 s session folder shared by the tests of this binary.
const std::string& sim_dir() {
  static const std::string dir = [] {
    const std::string d = "/tmp/armtrack-live-test-" + std::to_string(::getpid());
    std::filesystem::remove_all(d);
    Process sim({exe("sim"), "--pattern", "circle", "--duration", "60", "-o", d});
    if (sim.wait(120s) != 0) throw std::runtime_error("armtrack-sim failed");
    return d;
  }();
  return dir;
}

std::string patient_code(const char* what) { return std::string("LT") + what + std::to_string(::getpid()); }

/// The patient's session opener, inputs and fusion node as separate processes.
struct LiveSession {
  explicit LiveSession(std::string code) : patient(std::move(code)) {
    session = std::make_unique<Process>(
        std::vector<std::string>{exe("session"), "start", "--patient", patient, "--subject",
                                 sim_dir() + "/subject.yaml", "--camera", sim_dir() + "/camera.yaml"});
    start_fusion();
    imu = std::make_unique<Process>(feed("--imu"));
    start_vision();
  }
  std::vector<std::string> feed(const std::string& what) const {
    return {exe("live-feed"), "--session", sim_dir(), "--patients", patient, what};
  }
  /// `receive`: the fusion node's --receive (listener, its default, or waitset).
  void start_fusion(const std::string& receive = "listener") {
    fusion = std::make_unique<Process>(
        std::vector<std::string>{exe("fusion-node"), "--patients", patient, "--receive", receive});
  }
  void start_vision() { vision = std::make_unique<Process>(feed("--detections")); }

  std::string patient;
  std::unique_ptr<Process> session, fusion, imu, vision;
};

struct Received {
  Clock::time_point at;
  armtrack_msg_ArmState state;
};

/// ArmState and NodeHealth of one patient, seen by the test.
class Watch {
 public:
  explicit Watch(const std::string& patient)
      : sub_(p_, qos::partition_qos(qos::patient_partition(patient))),
        t_arm_(qos::make_topic<armtrack_msg_ArmState>(p_)),
        t_health_(qos::make_topic<armtrack_msg_NodeHealth>(p_)),
        t_det_(qos::make_topic<armtrack_msg_Detection>(p_)),
        arm_(qos::make_reader(sub_, t_arm_)),
        det_(qos::make_reader(sub_, t_det_)),
        health_(qos::make_reader(sub_, t_health_)),
        ws_(p_),
        cond_(arm_) {
    ws_.attach(cond_, 1);
  }
  /// Polls until pred(state) holds for a received state or the timeout; the time it held.
  std::optional<Clock::time_point> until(const std::function<bool(const armtrack_msg_ArmState&)>& pred,
                                         std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    while (Clock::now() < end) {
      for (const auto& r : poll())
        if (pred(r.state)) return r.at;
    }
    return std::nullopt;
  }
  std::vector<Received> poll() {
    ws_.wait(10ms);
    buf_.clear();
    arm_.take(buf_, 256);
    std::vector<Received> out;
    const auto now = Clock::now();
    for (const auto& s : buf_) {
      if (!s.info.valid_data) continue;
      out.push_back({now, s.data});
      if (s.data.flags != last_flags_) {  // a timeline of flag changes, for the test log
        std::printf("  t=%.3f s seq %llu flags %u -> %u\n",
                    std::chrono::duration<double>(now - t_created_).count(),
                    static_cast<unsigned long long>(s.data.sequence_number), last_flags_, s.data.flags);
        last_flags_ = s.data.flags;
      }
    }
    dbuf_.clear();
    det_.take(dbuf_, 64);
    if (!dbuf_.empty() && !last_detection_) last_detection_ = now;
    hbuf_.clear();
    health_.take(hbuf_, 64);
    for (const auto& h : hbuf_)
      if (h.info.valid_data && std::strcmp(h.data.topic, "armtrack/imu") == 0) imu_health_ = h.data;
    return out;
  }
  const armtrack_msg_NodeHealth& imu_health() const { return imu_health_; }
  /// When the test first received a Detection since the last reset (the vision input is on the bus).
  std::optional<Clock::time_point> last_detection_;

 private:
  dds::Participant p_;
  dds::Subscriber sub_;
  dds::Topic<armtrack_msg_ArmState> t_arm_;
  dds::Topic<armtrack_msg_NodeHealth> t_health_;
  dds::Topic<armtrack_msg_Detection> t_det_;
  dds::Reader<armtrack_msg_ArmState> arm_;
  dds::Reader<armtrack_msg_Detection> det_;
  dds::Reader<armtrack_msg_NodeHealth> health_;
  std::vector<dds::Sample<armtrack_msg_Detection>> dbuf_;
  dds::WaitSet ws_;
  dds::ReadCondition cond_;
  std::vector<dds::Sample<armtrack_msg_ArmState>> buf_;
  std::vector<dds::Sample<armtrack_msg_NodeHealth>> hbuf_;
  armtrack_msg_NodeHealth imu_health_{};
  uint32_t last_flags_ = 0;
  Clock::time_point t_created_ = Clock::now();
};

bool fused(const armtrack_msg_ArmState& s) {
  return (s.flags & armtrack_msg_ARM_INERTIAL_ONLY) == 0 && (s.flags & armtrack_msg_ARM_VISION_USED) != 0;
}
bool inertial_only(const armtrack_msg_ArmState& s) { return (s.flags & armtrack_msg_ARM_INERTIAL_ONLY) != 0; }
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

TEST(LiveFaults, vision_killed_flags_inertial_only_within_lease_and_fuses_again_after_restart) {
  const std::string patient = patient_code("vis");
  Watch watch(patient);
  LiveSession live(patient);
  ASSERT_TRUE(watch.until(fused, 30s)) << "never fused";
  std::this_thread::sleep_for(1s);

  const auto t_kill = Clock::now();
  live.vision->signal(SIGKILL);
  live.vision->wait(5s);
  const auto t_inertial = watch.until(inertial_only, 10s);
  ASSERT_TRUE(t_inertial) << "no ArmState flagged inertial-only after the vision input died";
  const double lease_s =
      std::chrono::duration<double>(qos::profile(qos::Stream::kDetection).liveliness_lease).count();
  std::printf("inertial-only flagged %.3f s after the kill (lease %.1f s)\n", seconds(*t_inertial - t_kill),
              lease_s);
  EXPECT_LE(seconds(*t_inertial - t_kill), lease_s);
  // Tracking goes on meanwhile: arm states keep coming, inertial only.
  ASSERT_TRUE(watch.until(inertial_only, 2s)) << "arm states stopped while vision was missing";

  std::this_thread::sleep_for(2s);
  const auto t_restart = Clock::now();
  watch.last_detection_.reset();
  live.start_vision();
  const auto t_fused = watch.until(fused, 15s);
  ASSERT_TRUE(t_fused) << "never fused again after the vision input came back";
  ASSERT_TRUE(watch.last_detection_);
  std::printf(
      "fused again %.3f s after the restart (process start and DDS discovery included); "
      "first detection on the bus %.3f s after the restart\n",
      seconds(*t_fused - t_restart), seconds(*watch.last_detection_ - t_restart));
  // Within 1 s of the restarted input's first detection on the bus; from the process start, DDS
  // discovery on a loaded 2-core machine gets 1 s more.
  EXPECT_LE(seconds(*t_fused - *watch.last_detection_), 1.0);
  EXPECT_LE(seconds(*t_fused - t_restart), 2.0);
}

TEST(LiveFaults, fusion_node_killed_and_restarted_resumes_from_session_info) {
  const std::string patient = patient_code("fus");
  Watch watch(patient);
  LiveSession live(patient);
  std::string session_id;
  ASSERT_TRUE(watch.until(
      [&](const armtrack_msg_ArmState& s) {
        session_id = s.session_id;
        return fused(s);
      },
      30s));
  live.fusion->signal(SIGKILL);
  live.fusion->wait(5s);
  std::this_thread::sleep_for(500ms);
  while (!watch.poll().empty()) {
  }
  const auto t_restart = Clock::now();
  // No session given: it must come from the durable SessionInfo. Restarted with the other way of
  // receiving (waitset instead of listener), so that both paths are tested end to end.
  live.start_fusion("waitset");
  std::string resumed_id;
  const auto t_back = watch.until(
      [&](const armtrack_msg_ArmState& s) {
        resumed_id = s.session_id;
        return true;
      },
      20s);
  ASSERT_TRUE(t_back) << "the restarted fusion node published nothing";
  std::printf("arm states again %.3f s after the fusion node's restart\n", seconds(*t_back - t_restart));
  EXPECT_EQ(resumed_id, session_id);
  EXPECT_TRUE(watch.until(fused, 10s)) << "restarted fusion node never fused";
}

TEST(LiveFaults, malformed_publisher_beside_a_good_stream_is_rejected_and_counted) {
  const std::string patient = patient_code("bad");
  Watch watch(patient);
  LiveSession live(patient);
  ASSERT_TRUE(watch.until(fused, 30s));
  Process bad(live.feed("--malformed"));
  std::this_thread::sleep_for(1s);
  // Over 4 s beside the malformed publisher: one arm state per good IMU sample, in order, fused.
  std::vector<Received> got;
  const auto end = Clock::now() + 4s;
  while (Clock::now() < end)
    for (auto& r : watch.poll()) got.push_back(r);
  ASSERT_GT(got.size(), 300u) << "arm states missing beside the malformed publisher";
  size_t not_fused = 0;
  for (size_t i = 1; i < got.size(); ++i) {
    const auto& a = got[i - 1].state;
    const auto& b = got[i].state;
    EXPECT_EQ(b.sequence_number, a.sequence_number + 1) << "a gap in the arm states";
    const int64_t dt = b.t_meas_ns - a.t_meas_ns;
    EXPECT_GT(dt, 5'000'000) << "arm state times not the good stream's 10 ms grid";
    EXPECT_LT(dt, 15'000'000) << "arm state times not the good stream's 10 ms grid";
    EXPECT_TRUE(std::isfinite(b.p_wrist_W.x) && std::isfinite(b.p_wrist_W.y) && std::isfinite(b.p_wrist_W.z));
    if (inertial_only(b)) ++not_fused;
  }
  EXPECT_EQ(not_fused, 0u);
  // The fusion node counted the malformed ones (NodeHealth once a second).
  std::this_thread::sleep_for(1500ms);
  watch.poll();
  EXPECT_GT(watch.imu_health().samples_rejected, 100u) << watch.imu_health().status;
  const std::string status = watch.imu_health().status;
  for (const char* reason : {"not finite", "wrong sensor", "out of order", "from the future"})
    EXPECT_NE(status.find(reason), std::string::npos) << "'" << reason << "' not counted: " << status;
}
