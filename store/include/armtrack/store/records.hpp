#pragma once
// Plain records at the session store's interface: one struct per armtrack topic, holding what the DDS
// sample holds plus the receipt time. No DDS types here, so the store is testable without a bus; the
// recorder node converts. Times are integer ns since the Unix epoch (as in idl/armtrack.idl).
#include <armtrack/estimator/types.hpp>

#include <array>
#include <cstdint>
#include <string>

namespace armtrack::store {

using Vec3 = std::array<double, 3>;

/// Row id of a session in one database (what `armtrack sessions info ID` takes as ID).
using SessionKey = std::int64_t;

/// kIncomplete: the session ended, but samples were lost while recording (disk full or unwritable
/// longer than the queue could hold, or the queue full).
enum class SessionStatus { kOpen, kComplete, kInterrupted, kIncomplete };
const char* to_string(SessionStatus status);

/// A session's description, from SessionInfo (plus what the store knows).
struct SessionMeta {
  std::string patient_id;           ///< pseudonymous code [A-Za-z0-9_-]{1,64}
  std::string session_id;           ///< unique, sortable by start time
  std::int64_t t_start_ns = 0;      ///< ns since epoch
  std::int64_t t_end_ns = 0;        ///< 0 while open
  est::Subject subject;             ///< arm model of the session
  est::CameraModel camera;          ///< calibration of the camera
  std::uint32_t camera_id = 0;      ///< CameraCalibration.camera_id
  std::uint32_t imu_sensor_id = 0;  ///< the IMU the session tracks
  std::string software_version;     ///< of the opener (SessionInfo.software_version)
  std::string pattern;              ///< exercise pattern when known, else ""
  bool playback = false;            ///< the session was itself a playback
  double playback_rate = 0.0;       ///< 1 = real time; 0 when not playback
};

/// A stored session: its meta plus the store's bookkeeping.
struct SessionRow {
  SessionKey key = 0;
  SessionMeta meta;
  SessionStatus status = SessionStatus::kOpen;
  std::string recorder_version;       ///< version of the armtrack that recorded it
  std::int64_t t_last_sample_ns = 0;  ///< latest measurement time stored (ends interrupted sessions)
};

/// ImuSample + receipt time.
struct ImuRecord {
  std::uint32_t sensor_id = 0;
  std::uint64_t sequence_number = 0;
  std::int64_t t_meas_ns = 0;                       ///< measurement time
  std::int64_t t_recv_ns = 0;                       ///< when the recorder received it
  std::array<double, 4> q_W_B{1.0, 0.0, 0.0, 0.0};  ///< w, x, y, z
  Vec3 f_B{};                                       ///< m/s^2
  Vec3 omega_B{};                                   ///< rad/s
  Vec3 m_B{};                                       ///< device units
  bool has_magnetometer = false;
  std::uint32_t flags = 0;  ///< IMU_* bits of the IDL
};

enum class DetectionState : std::int32_t { kOk = 0, kOccluded = 1, kLost = 2 };

/// Detection + receipt time.
struct DetectionRecord {
  std::uint32_t camera_id = 0;
  std::uint64_t frame_number = 0;
  std::int64_t t_exposure_ns = 0;
  std::int64_t t_recv_ns = 0;
  std::int64_t exposure_duration_ns = 0;
  DetectionState state = DetectionState::kOk;
  double u_px = 0.0;
  double v_px = 0.0;
  double blob_area_px = 0.0;
  double ellipse_major_px = 0.0;
  double ellipse_minor_px = 0.0;
  double ellipse_angle_deg = 0.0;
  double confidence = 0.0;
};

/// ArmState.flags bits (mirror of the IDL's ARM_* constants).
constexpr std::uint32_t kArmVisionUsed = 1;
constexpr std::uint32_t kArmOccluded = 2;
constexpr std::uint32_t kArmInertialOnly = 4;
constexpr std::uint32_t kArmPlayback = 8;
constexpr std::uint32_t kArmOutlierRejected = 16;
constexpr std::uint32_t kArmAmbiguous = 32;  ///< two roots undecided: the covariances span both

/// ArmState + receipt time.
struct ArmStateRecord {
  std::uint64_t sequence_number = 0;
  std::int64_t t_meas_ns = 0;
  std::int64_t t_recv_ns = 0;
  std::int64_t t_input_source_ns = 0;
  Vec3 p_wrist_W{};
  Vec3 p_elbow_W{};
  Vec3 p_shoulder_W{};
  Vec3 v_wrist_W{};
  std::array<double, 9> cov_wrist_W{};  ///< m^2, row-major
  double elbow_flexion_deg = 0.0;
  double shoulder_elevation_deg = 0.0;
  double shoulder_plane_deg = 0.0;
  double shoulder_rotation_deg = 0.0;
  std::int32_t method = 3;  ///< EstimationMethod of the IDL (3 = EKF_LM)
  std::uint32_t flags = 0;  ///< kArm* bits
  double constraint_residual_m = 0.0;
  std::array<double, 9> cov_elbow_W{};  ///< m^2, row-major (schema 2; 0 in sessions recorded before)
};

/// `r` as the store keeps it: every estimated value at float32 precision (24 significant bits: 60 nm
/// at 1 m, 6e-6 degree at 100 degrees), as C3D and OpenSim's files hold marker data; times, counters
/// and flags exactly. Below that precision an estimate's bits are the solver's rounding noise, which
/// neither the link's XOR deltas nor zstd can shrink: they were half of what the link carried (an
/// ArmState row compressed to 190 bytes at full precision, 100 at float32, measured on a 1-hour
/// session). Measurements (IMU samples, detections) are stored as they came. A value beyond float32's
/// range, or not finite, is kept as it is. Idempotent.
ArmStateRecord stored_precision(ArmStateRecord r);

/// NodeHealth + receipt time (stored with the patient's open session, if any).
struct HealthRecord {
  std::string node;
  std::string topic;
  std::int64_t t_ns = 0;
  std::int64_t t_recv_ns = 0;
  bool reader = false;
  double rate_hz = 0.0;
  double expected_rate_hz = 0.0;
  std::uint64_t samples = 0;
  std::uint64_t deadline_missed = 0;
  bool alive = false;
  std::uint32_t matched = 0;
  std::uint64_t samples_lost = 0;
  std::uint64_t samples_rejected = 0;
  double latency_p50_us = 0.0;
  double latency_p99_us = 0.0;
  double latency_max_us = 0.0;
  std::uint32_t alarms = 0;
  std::string status;
};

/// One arm-state track of a session: the live fusion output, or a re-fusion.
struct TrackRow {
  std::int64_t id = 0;
  SessionKey session = 0;
  std::string name;      ///< "live", "refusion-1", ...
  std::string method;    ///< e.g. "ekf-lm", "ekf-lm+smooth"
  std::string settings;  ///< free text: the options used
  std::int64_t created_ns = 0;
  std::int64_t samples = 0;
};

/// ArmState <-> estimator conversion helpers (for exports, metrics and re-fusion).
est::ArmEstimate to_estimate(const ArmStateRecord& r);
ArmStateRecord from_estimate(const est::ArmEstimate& e, std::int64_t t_ns);

}  // namespace armtrack::store
