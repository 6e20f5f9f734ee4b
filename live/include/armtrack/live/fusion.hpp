#pragma once
// The fusion of one patient, free of DDS entities: bus samples in, ArmState and NodeHealth out.
// The fusion node owns one per patient and only moves samples between the bus and this class.
//
//  - Subject and camera come from the patient's SessionInfo: a new open session (re)creates the
//    tracker; a closed session, or its opener leaving, ends it (no more arm states).
//  - Inputs go to the estimator with their MEASUREMENT times, in arrival order; a late detection is
//    re-propagated inside est::Tracker. States already published are not revised.
//  - Every accepted IMU sample gives an ArmState at once (once the tracker has its first fix), with
//    t_input_source_ns = the sample's DDS source timestamp so that latency can be measured.
//  - Vision missing (no detection within vision_timeout_s, or the detection writer's liveliness
//    lost) flags ARM_INERTIAL_ONLY; IMU missing raises an alarm in NodeHealth.
//  - NaN, too old, from the future, out-of-order or wrong-sensor samples are rejected and counted.
//  - The fixed-lag track (issue #16, est::FixedLagSmoother, not for the deterministic method): each
//    IMU sample's state once the data reach lag_s past it, taken with take_lagged() (TRACK_LAGGED,
//    lag_s set, its own sequence numbers; t_meas_ns and t_input_source_ns are the sample's own). They
//    come in bursts of one smoother node (4 samples at 100 Hz). A tracker restarted (reacquisition) or
//    ended (session closed) first gives out what its smoother still holds, with less than lag_s behind.
//  - The wall clock stepping back (NTP) is noticed from `now`: the order checks continue from the
//    stepped time and the estimator's time is shifted by the step, so that it never runs backwards;
//    ArmStates keep their IMU sample's own stamp. Said in NodeHealth.
#include <armtrack/dds/types.hpp>
#include <armtrack/estimator/tracker.hpp>
#include <armtrack/live/health.hpp>
#include <armtrack/live/input_gate.hpp>

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace armtrack::live {

struct FusionOptions {
  std::string method =
      "auto";  ///< auto (ekf-lm forearm / deterministic upper arm), ekf-lm, ekf, inertial, deterministic
  double history_s = 2.0;  ///< how late a detection may arrive and still be fused, s
  bool gyro_aided_orientation =
      true;                       ///< filter the sensor's orientation with its gyro (orientation_filter.hpp)
  GateOptions gate;               ///< input checks (age, future)
  double vision_timeout_s = 0.2;  ///< no detection for this long = vision missing (the detection deadline)
  double imu_timeout_s = 0.25;    ///< no IMU sample for this long = IMU missing (alarm)
  bool check_sensor_id = true;    ///< reject IMU samples whose sensor_id differs from SessionInfo's
  double reacquire_after_s =
      1.0;  ///< vision back after missing this long: restart the tracker from its pixels, s (0: never)
  double lag_s = 0.5;  ///< the fixed-lag track's L, s (< 0: no lagged track)
};

/// Parses a method name; nullopt for an unknown one. "auto" gives nullopt too (decided per subject).
std::optional<est::Method> parse_method(const std::string& name);

/// Reader-side DDS statuses of one input stream, polled by the node.
struct ReaderStatus {
  uint64_t deadline_missed = 0;  ///< total so far
  uint32_t alive_writers = 0;
  uint32_t matched = 0;
  uint64_t lost = 0;
  uint64_t rejected = 0;
};

class PatientFusion {
 public:
  PatientFusion(std::string patient_id, FusionOptions options);

  /// A SessionInfo sample of the patient. Returns true when the session changed (opened/closed).
  /// An open session that session_problem() finds unusable is refused (counted, said in NodeHealth).
  bool on_session(const armtrack_msg_SessionInfo& info);
  /// The SessionInfo instance of `session_id` lost its writer (the opener left): the session ends.
  bool on_session_gone(const std::string& session_id);
  /// One IMU sample and its DDS source timestamp; the ArmState to publish, if any.
  std::optional<armtrack_msg_ArmState> on_imu(const armtrack_msg_ImuSample& s, int64_t source_ts_ns,
                                              int64_t now_ns);
  void on_detection(const armtrack_msg_Detection& d, int64_t now_ns);
  /// The lagged track's states that became ready since the last call, oldest first.
  std::vector<armtrack_msg_ArmState> take_lagged();
  /// The ArmState was written at publish_ns (latency measurement -> publish).
  void on_published(const armtrack_msg_ArmState& s, int64_t publish_ns);
  void set_imu_status(const ReaderStatus& st);
  void set_detection_status(const ReaderStatus& st);
  void set_arm_state_matched(uint32_t matched) { arm_out_.matched = matched; }

  /// The NodeHealth reports of this patient (imu in, detection in, arm_state out); resets the periods.
  std::vector<armtrack_msg_NodeHealth> health(const std::string& node, int64_t now_ns);

  bool session_open() const { return session_.has_value(); }
  std::string session_id() const;
  const std::string& patient_id() const { return patient_; }
  bool vision_ok(int64_t now_ns) const;
  bool imu_ok(int64_t now_ns) const;
  const RejectCounts& imu_rejects() const { return imu_gate_.counts(); }
  const RejectCounts& detection_rejects() const { return det_gate_.counts(); }
  uint64_t arm_states() const { return arm_out_.samples; }
  uint64_t lagged_states() const { return lagged_sequence_; }
  uint64_t sessions_refused() const { return sessions_refused_; }
  /// Estimates that came out non-finite (never published; the tracker restarted from the next data).
  uint64_t estimates_dropped() const { return estimates_dropped_; }

 private:
  void open(const armtrack_msg_SessionInfo& info);
  void make_tracker();
  void end_tracker();  // the lagged track's remaining states into lagged_out_, then no tracker
  void collect_lagged();
  int64_t session_clock(int64_t wall_ns) const;

  std::string patient_;
  FusionOptions options_;
  std::optional<armtrack_msg_SessionInfo> session_;
  std::unique_ptr<est::Tracker> tracker_;
  InputGate imu_gate_, det_gate_;
  StreamStats imu_in_, det_in_, arm_out_;
  uint64_t sequence_ = 0;
  // The lagged track: the fed IMU samples' stamps (estimator time, t_meas_ns, source timestamp) until
  // their lagged state is out, and the states ready to publish.
  struct FedImu {
    double t;
    int64_t t_meas_ns, source_ts_ns;
  };
  std::deque<FedImu> fed_;
  std::vector<armtrack_msg_ArmState> lagged_out_;
  uint64_t lagged_sequence_ = 0;
  int64_t last_imu_wall_ns_ = 0;
  int64_t last_det_wall_ns_ = 0;
  int64_t last_fused_wall_ns_ = 0;
  bool vision_alive_ = true;
  uint64_t no_session_dropped_ = 0;
  uint64_t inertial_only_states_ = 0;
  uint64_t reacquisitions_ = 0;
  void note_clock(int64_t now_ns);
  ClockStepDetector clock_;  // the wall clock stepping back: estimator time is kept running
  uint64_t sessions_refused_ = 0;
  uint64_t estimates_dropped_ = 0;
  bool note_non_finite(const armtrack_msg_ArmState& s, const char* track);
  std::string last_refusal_;  // "session ID refused: why" (the latest)
};

}  // namespace armtrack::live
