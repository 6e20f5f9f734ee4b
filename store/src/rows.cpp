#include "rows.hpp"

namespace armtrack::store::detail {
namespace {

std::int64_t i(std::uint64_t v) { return static_cast<std::int64_t>(v); }

// Binds consecutive doubles starting at column `c`; returns the next column.
template <std::size_t N>
int bind_all(Statement& s, int c, const std::array<double, N>& v) {
  for (double x : v) s.bind(c++, x);
  return c;
}

template <std::size_t N>
int read_all(const Statement& s, int c, std::array<double, N>& v) {
  for (double& x : v) x = s.f64(c++);
  return c;
}

}  // namespace

void insert(Statement& s, SessionKey key, const ImuRecord& r) {
  s.bind(1, key).bind(2, std::int64_t{r.sensor_id}).bind(3, i(r.sequence_number));
  s.bind(4, r.t_meas_ns).bind(5, r.t_recv_ns);
  int c = bind_all(s, 6, r.q_W_B);
  c = bind_all(s, c, r.f_B);
  c = bind_all(s, c, r.omega_B);
  c = bind_all(s, c, r.m_B);
  s.bind(c, std::int64_t{r.has_magnetometer}).bind(c + 1, std::int64_t{r.flags});
  s.run();
}

void insert(Statement& s, SessionKey key, const DetectionRecord& r) {
  s.bind(1, key).bind(2, std::int64_t{r.camera_id}).bind(3, i(r.frame_number));
  s.bind(4, r.t_exposure_ns).bind(5, r.t_recv_ns).bind(6, r.exposure_duration_ns);
  s.bind(7, std::int64_t{static_cast<std::int32_t>(r.state)});
  s.bind(8, r.u_px).bind(9, r.v_px).bind(10, r.blob_area_px).bind(11, r.ellipse_major_px);
  s.bind(12, r.ellipse_minor_px).bind(13, r.ellipse_angle_deg).bind(14, r.confidence);
  s.run();
}

void insert(Statement& s, std::int64_t track, const ArmStateRecord& record) {
  const ArmStateRecord r = stored_precision(record);
  s.bind(1, track).bind(2, i(r.sequence_number)).bind(3, r.t_meas_ns).bind(4, r.t_recv_ns);
  s.bind(5, r.t_input_source_ns);
  int c = bind_all(s, 6, r.p_wrist_W);
  c = bind_all(s, c, r.p_elbow_W);
  c = bind_all(s, c, r.p_shoulder_W);
  c = bind_all(s, c, r.v_wrist_W);
  c = bind_all(s, c, r.cov_wrist_W);
  s.bind(c, r.elbow_flexion_deg).bind(c + 1, r.shoulder_elevation_deg);
  s.bind(c + 2, r.shoulder_plane_deg).bind(c + 3, r.shoulder_rotation_deg);
  s.bind(c + 4, std::int64_t{r.method}).bind(c + 5, std::int64_t{r.flags});
  s.bind(c + 6, r.constraint_residual_m);
  bind_all(s, c + 7, r.cov_elbow_W);
  s.run();
}

void insert(Statement& s, SessionKey key, const HealthRecord& r) {
  s.bind(1, key).bind(2, r.node).bind(3, r.topic).bind(4, r.t_ns).bind(5, r.t_recv_ns);
  s.bind(6, std::int64_t{r.reader}).bind(7, r.rate_hz).bind(8, r.expected_rate_hz);
  s.bind(9, i(r.samples)).bind(10, i(r.deadline_missed)).bind(11, std::int64_t{r.alive});
  s.bind(12, std::int64_t{r.matched}).bind(13, i(r.samples_lost)).bind(14, i(r.samples_rejected));
  s.bind(15, r.latency_p50_us).bind(16, r.latency_p99_us).bind(17, r.latency_max_us);
  s.bind(18, std::int64_t{r.alarms}).bind(19, r.status);
  s.run();
}

ImuRecord read_imu(const Statement& s, int c) {
  ImuRecord r;
  r.sensor_id = static_cast<std::uint32_t>(s.i64(c));
  r.sequence_number = static_cast<std::uint64_t>(s.i64(c + 1));
  r.t_meas_ns = s.i64(c + 2);
  r.t_recv_ns = s.i64(c + 3);
  c = read_all(s, c + 4, r.q_W_B);
  c = read_all(s, c, r.f_B);
  c = read_all(s, c, r.omega_B);
  c = read_all(s, c, r.m_B);
  r.has_magnetometer = s.i64(c) != 0;
  r.flags = static_cast<std::uint32_t>(s.i64(c + 1));
  return r;
}

DetectionRecord read_detection(const Statement& s, int c) {
  DetectionRecord r;
  r.camera_id = static_cast<std::uint32_t>(s.i64(c));
  r.frame_number = static_cast<std::uint64_t>(s.i64(c + 1));
  r.t_exposure_ns = s.i64(c + 2);
  r.t_recv_ns = s.i64(c + 3);
  r.exposure_duration_ns = s.i64(c + 4);
  r.state = static_cast<DetectionState>(s.i64(c + 5));
  r.u_px = s.f64(c + 6);
  r.v_px = s.f64(c + 7);
  r.blob_area_px = s.f64(c + 8);
  r.ellipse_major_px = s.f64(c + 9);
  r.ellipse_minor_px = s.f64(c + 10);
  r.ellipse_angle_deg = s.f64(c + 11);
  r.confidence = s.f64(c + 12);
  return r;
}

ArmStateRecord read_arm_state(const Statement& s, int c) {
  ArmStateRecord r;
  r.sequence_number = static_cast<std::uint64_t>(s.i64(c));
  r.t_meas_ns = s.i64(c + 1);
  r.t_recv_ns = s.i64(c + 2);
  r.t_input_source_ns = s.i64(c + 3);
  c = read_all(s, c + 4, r.p_wrist_W);
  c = read_all(s, c, r.p_elbow_W);
  c = read_all(s, c, r.p_shoulder_W);
  c = read_all(s, c, r.v_wrist_W);
  c = read_all(s, c, r.cov_wrist_W);
  r.elbow_flexion_deg = s.f64(c);
  r.shoulder_elevation_deg = s.f64(c + 1);
  r.shoulder_plane_deg = s.f64(c + 2);
  r.shoulder_rotation_deg = s.f64(c + 3);
  r.method = static_cast<std::int32_t>(s.i64(c + 4));
  r.flags = static_cast<std::uint32_t>(s.i64(c + 5));
  r.constraint_residual_m = s.f64(c + 6);
  if (s.columns() >= c + 7 + 9) read_all(s, c + 7, r.cov_elbow_W);  // schema 2 (a schema-1 file read-only: 0)
  return r;
}

HealthRecord read_health(const Statement& s, int c) {
  HealthRecord r;
  r.node = s.text(c);
  r.topic = s.text(c + 1);
  r.t_ns = s.i64(c + 2);
  r.t_recv_ns = s.i64(c + 3);
  r.reader = s.i64(c + 4) != 0;
  r.rate_hz = s.f64(c + 5);
  r.expected_rate_hz = s.f64(c + 6);
  r.samples = static_cast<std::uint64_t>(s.i64(c + 7));
  r.deadline_missed = static_cast<std::uint64_t>(s.i64(c + 8));
  r.alive = s.i64(c + 9) != 0;
  r.matched = static_cast<std::uint32_t>(s.i64(c + 10));
  r.samples_lost = static_cast<std::uint64_t>(s.i64(c + 11));
  r.samples_rejected = static_cast<std::uint64_t>(s.i64(c + 12));
  r.latency_p50_us = s.f64(c + 13);
  r.latency_p99_us = s.f64(c + 14);
  r.latency_max_us = s.f64(c + 15);
  r.alarms = static_cast<std::uint32_t>(s.i64(c + 16));
  r.status = s.text(c + 17);
  return r;
}

}  // namespace armtrack::store::detail
