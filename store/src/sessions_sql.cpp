// sessions table rows <-> SessionMeta.
#include <armtrack/version.hpp>

#include <sstream>

#include "rows.hpp"

namespace armtrack::store::detail {
namespace {

std::string camera_params(const est::CameraModel& c) {
  std::ostringstream o;
  o.precision(17);
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) o << c.K(r, k) << ' ';
  for (int k = 0; k < 5; ++k) o << c.dist(k) << ' ';
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) o << c.R_cw(r, k) << ' ';
  o << c.t_cw.x() << ' ' << c.t_cw.y() << ' ' << c.t_cw.z();
  return o.str();
}

void parse_camera_params(const std::string& text, est::CameraModel& c) {
  std::istringstream in(text);
  double v[26] = {};
  for (double& x : v)
    if (!(in >> x)) return;  // absent or damaged: keep the default camera
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c.K(r, k) = v[3 * r + k];
  for (int k = 0; k < 5; ++k) c.dist(k) = v[9 + k];
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c.R_cw(r, k) = v[14 + 3 * r + k];
  c.t_cw = Eigen::Vector3d(v[23], v[24], v[25]);
}

SessionStatus parse_status(const std::string& s) {
  if (s == "complete") return SessionStatus::kComplete;
  if (s == "interrupted") return SessionStatus::kInterrupted;
  if (s == "incomplete") return SessionStatus::kIncomplete;
  return SessionStatus::kOpen;
}

}  // namespace

SessionRow read_session(const Statement& s) {
  SessionRow row;
  row.key = s.i64(0);
  auto& m = row.meta;
  m.patient_id = s.text(1);
  m.session_id = s.text(2);
  m.t_start_ns = s.i64(3);
  m.t_end_ns = s.i64(4);
  row.status = parse_status(s.text(5));
  m.pattern = s.text(6);
  m.software_version = s.text(7);
  row.recorder_version = s.text(8);
  m.playback = s.i64(9) != 0;
  m.playback_rate = s.f64(10);
  m.imu_sensor_id = static_cast<std::uint32_t>(s.i64(11));
  if (!s.is_null(12)) {
    m.subject.upper_arm_length = s.f64(12);
    m.subject.forearm_length = s.f64(13);
    m.subject.p_shoulder_W = Eigen::Vector3d(s.f64(14), s.f64(15), s.f64(16));
    m.subject.imu_segment =
        s.text(17) == "upper_arm" ? est::ImuSegment::kUpperArm : est::ImuSegment::kForearm;
    m.subject.side = s.text(18) == "left" ? est::Side::kLeft : est::Side::kRight;
    m.subject.forward_W = Eigen::Vector3d(s.f64(19), s.f64(20), s.f64(21));
  }
  m.camera_id = static_cast<std::uint32_t>(s.i64(22));
  if (!s.is_null(23)) {
    m.camera.image_width = static_cast<int>(s.i64(23));
    m.camera.image_height = static_cast<int>(s.i64(24));
    parse_camera_params(s.text(25), m.camera);
  }
  row.t_last_sample_ns = s.i64(26);
  return row;
}

void upsert_session(sqlite3* db, SessionKey key, const SessionMeta& m) {
  Statement s(db, R"sql(
    INSERT INTO sessions (id, patient_id, session_id, t_start_ns, t_end_ns, status, pattern,
      software_version, recorder_version, playback, playback_rate, imu_sensor_id, upper_arm_length_m,
      forearm_length_m, shoulder_x, shoulder_y, shoulder_z, imu_segment, side, forward_x, forward_y,
      forward_z, camera_id, image_width, image_height, camera_params)
    VALUES (?, ?, ?, ?, 0, 'open', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)
    ON CONFLICT (patient_id, session_id) DO UPDATE SET status = 'open', t_end_ns = 0,
      pattern = excluded.pattern, software_version = excluded.software_version,
      upper_arm_length_m = excluded.upper_arm_length_m, forearm_length_m = excluded.forearm_length_m,
      shoulder_x = excluded.shoulder_x, shoulder_y = excluded.shoulder_y,
      shoulder_z = excluded.shoulder_z, imu_segment = excluded.imu_segment, side = excluded.side,
      forward_x = excluded.forward_x, forward_y = excluded.forward_y, forward_z = excluded.forward_z,
      camera_id = excluded.camera_id, image_width = excluded.image_width,
      image_height = excluded.image_height, camera_params = excluded.camera_params)sql");
  const auto& sub = m.subject;
  s.bind(1, key).bind(2, m.patient_id).bind(3, m.session_id).bind(4, m.t_start_ns);
  s.bind(5, m.pattern).bind(6, m.software_version).bind(7, std::string(kVersion));
  s.bind(8, std::int64_t{m.playback}).bind(9, m.playback_rate).bind(10, std::int64_t{m.imu_sensor_id});
  s.bind(11, sub.upper_arm_length).bind(12, sub.forearm_length);
  s.bind(13, sub.p_shoulder_W.x()).bind(14, sub.p_shoulder_W.y()).bind(15, sub.p_shoulder_W.z());
  s.bind(16, std::string(sub.imu_segment == est::ImuSegment::kUpperArm ? "upper_arm" : "forearm"));
  s.bind(17, std::string(sub.side == est::Side::kLeft ? "left" : "right"));
  s.bind(18, sub.forward_W.x()).bind(19, sub.forward_W.y()).bind(20, sub.forward_W.z());
  s.bind(21, std::int64_t{m.camera_id}).bind(22, std::int64_t{m.camera.image_width});
  s.bind(23, std::int64_t{m.camera.image_height}).bind(24, camera_params(m.camera));
  s.run();
}

void close_session(sqlite3* db, SessionKey key, std::int64_t t_end_ns, bool samples_lost) {
  Statement s(db, "UPDATE sessions SET status = ?, t_end_ns = ? WHERE id = ?");
  s.bind(1, std::string(samples_lost ? "incomplete" : "complete")).bind(2, t_end_ns).bind(3, key);
  s.run();
}

}  // namespace armtrack::store::detail
