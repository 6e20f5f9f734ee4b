#pragma once
// Synthetic session data for the store tests: a 100 Hz IMU, 25 Hz detections, 100 Hz arm states of a
// wrist moving on a circle, and a temporary folder that removes itself.
#include <unistd.h>
#include <armtrack/store/records.hpp>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

namespace armtrack::store::testing {

inline constexpr std::int64_t kT0 = 1'765'500'000'000'000'000;  // 2025-12-12, ns
inline constexpr std::int64_t kImuPeriod = 10'000'000;          // 100 Hz
inline constexpr double kPi = 3.14159265358979323846;

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    char tmpl[] = "/tmp/armtrack-store-XXXXXX";
    path = ::mkdtemp(tmpl);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

inline SessionMeta meta(const std::string& patient, const std::string& session, std::int64_t t0 = kT0) {
  SessionMeta m;
  m.patient_id = patient;
  m.session_id = session;
  m.t_start_ns = t0;
  m.software_version = "test";
  m.pattern = "circle";
  m.subject.p_shoulder_W = Eigen::Vector3d(0.0, 0.0, 1.4);
  m.camera.K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
  m.camera.t_cw = Eigen::Vector3d(0.1, -0.2, 2.0);
  return m;
}

inline ImuRecord imu(std::uint64_t i, std::int64_t t0 = kT0) {
  ImuRecord r;
  r.sensor_id = 7;
  r.sequence_number = i;
  r.t_meas_ns = t0 + static_cast<std::int64_t>(i) * kImuPeriod;
  r.t_recv_ns = r.t_meas_ns + 300'000;
  const double a = 0.01 * static_cast<double>(i);
  r.q_W_B = {std::cos(a / 2), 0.0, 0.0, std::sin(a / 2)};
  r.f_B = {0.1 * std::sin(a), 0.2, 9.81};
  r.omega_B = {0.0, 0.0, 1.0};
  r.flags = 7;
  return r;
}

inline DetectionRecord detection(std::uint64_t i, std::int64_t t0 = kT0) {
  DetectionRecord d;
  d.camera_id = 1;
  d.frame_number = i;
  d.t_exposure_ns = t0 + static_cast<std::int64_t>(i) * 4 * kImuPeriod + 1'000'000;
  d.t_recv_ns = d.t_exposure_ns + 30'000'000;
  d.state = i % 50 == 49 ? DetectionState::kOccluded : DetectionState::kOk;
  d.u_px = 320.0 + 50.0 * std::cos(0.04 * static_cast<double>(i));
  d.v_px = 240.0 + 50.0 * std::sin(0.04 * static_cast<double>(i));
  d.confidence = 0.9;
  return d;
}

/// Wrist on a 0.15 m circle in the frontal plane (x-z) at 0.5 Hz; elbow between shoulder and wrist.
inline ArmStateRecord arm_state(std::uint64_t i, std::int64_t t0 = kT0) {
  ArmStateRecord a;
  a.sequence_number = i;
  a.t_meas_ns = t0 + static_cast<std::int64_t>(i) * kImuPeriod;
  a.t_recv_ns = a.t_meas_ns + 200'000;
  const double t = static_cast<double>(i) * 0.01, w = 2 * kPi * 0.5;
  a.p_shoulder_W = {0.0, 0.0, 1.4};
  a.p_wrist_W = {0.15 * std::cos(w * t), 0.45, 1.2 + 0.15 * std::sin(w * t)};
  a.p_elbow_W = {0.05 * std::cos(w * t), 0.2, 1.15};
  a.v_wrist_W = {-0.15 * w * std::sin(w * t), 0.0, 0.15 * w * std::cos(w * t)};
  a.elbow_flexion_deg = 60.0 + 20.0 * std::sin(w * t);
  a.shoulder_elevation_deg = 45.0 + 10.0 * std::cos(w * t);
  a.shoulder_plane_deg = 70.0;
  a.shoulder_rotation_deg = 5.0;
  a.flags = i % 4 == 0 ? kArmVisionUsed : 0u;
  a.cov_elbow_W = {4e-4, 1e-5, 0.0, 1e-5, 2e-4, 0.0, 0.0, 0.0, 1e-4 + 1e-7 * static_cast<double>(i)};
  return a;
}

}  // namespace armtrack::store::testing
