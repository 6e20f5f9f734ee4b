#include "convert.hpp"

#include <armtrack/live/convert.hpp>

namespace armtrack::recorder {
namespace {

store::Vec3 v(const armtrack_msg_Vec3& x) { return {x.x, x.y, x.z}; }

}  // namespace

store::SessionMeta to_meta(const armtrack_msg_SessionInfo& s) {
  store::SessionMeta m;
  m.patient_id = s.patient_id;
  m.session_id = s.session_id;
  m.t_start_ns = s.t_start_ns;
  m.t_end_ns = s.t_end_ns;
  m.subject = live::to_est(s.subject);
  m.camera = live::to_est(s.camera);
  m.camera_id = s.camera.camera_id;
  m.imu_sensor_id = s.imu_sensor_id;
  m.software_version = s.software_version;
  m.pattern = s.pattern;
  m.playback = s.playback;
  m.playback_rate = s.playback_rate;
  return m;
}

store::ImuRecord to_record(const armtrack_msg_ImuSample& s, std::int64_t t_recv_ns) {
  store::ImuRecord r;
  r.sensor_id = s.sensor_id;
  r.sequence_number = s.sequence_number;
  r.t_meas_ns = s.t_meas_ns;
  r.t_recv_ns = t_recv_ns;
  r.q_W_B = {s.q_W_B.w, s.q_W_B.x, s.q_W_B.y, s.q_W_B.z};
  r.f_B = v(s.f_B);
  r.omega_B = v(s.omega_B);
  r.m_B = v(s.m_B);
  r.has_magnetometer = s.has_magnetometer;
  r.flags = s.flags;
  return r;
}

store::DetectionRecord to_record(const armtrack_msg_Detection& d, std::int64_t t_recv_ns) {
  store::DetectionRecord r;
  r.camera_id = d.camera_id;
  r.frame_number = d.frame_number;
  r.t_exposure_ns = d.t_exposure_ns;
  r.t_recv_ns = t_recv_ns;
  r.exposure_duration_ns = d.exposure_duration_ns;
  r.state = static_cast<store::DetectionState>(d.state);
  r.u_px = d.u_px;
  r.v_px = d.v_px;
  r.blob_area_px = d.blob_area_px;
  r.ellipse_major_px = d.ellipse_major_px;
  r.ellipse_minor_px = d.ellipse_minor_px;
  r.ellipse_angle_deg = d.ellipse_angle_deg;
  r.confidence = d.confidence;
  return r;
}

store::ArmStateRecord to_record(const armtrack_msg_ArmState& a, std::int64_t t_recv_ns) {
  store::ArmStateRecord r;
  r.sequence_number = a.sequence_number;
  r.t_meas_ns = a.t_meas_ns;
  r.t_recv_ns = t_recv_ns;
  r.t_input_source_ns = a.t_input_source_ns;
  r.p_wrist_W = v(a.p_wrist_W);
  r.p_elbow_W = v(a.p_elbow_W);
  r.p_shoulder_W = v(a.p_shoulder_W);
  r.v_wrist_W = v(a.v_wrist_W);
  for (std::size_t i = 0; i < 9; ++i) {
    r.cov_wrist_W[i] = a.cov_wrist_W[i];
    r.cov_elbow_W[i] = a.cov_elbow_W[i];
  }
  r.elbow_flexion_deg = a.elbow_flexion_deg;
  r.shoulder_elevation_deg = a.shoulder_elevation_deg;
  r.shoulder_plane_deg = a.shoulder_plane_deg;
  r.shoulder_rotation_deg = a.shoulder_rotation_deg;
  r.method = static_cast<std::int32_t>(a.method);
  r.flags = a.flags;
  r.constraint_residual_m = a.constraint_residual_m;
  return r;
}

store::HealthRecord to_record(const armtrack_msg_NodeHealth& h, std::int64_t t_recv_ns) {
  store::HealthRecord r;
  r.node = h.node;
  r.topic = h.topic;
  r.t_ns = h.t_ns;
  r.t_recv_ns = t_recv_ns;
  r.reader = h.reader;
  r.rate_hz = h.rate_hz;
  r.expected_rate_hz = h.expected_rate_hz;
  r.samples = h.samples;
  r.deadline_missed = h.deadline_missed;
  r.alive = h.alive;
  r.matched = h.matched;
  r.samples_lost = h.samples_lost;
  r.samples_rejected = h.samples_rejected;
  r.latency_p50_us = h.latency_p50_us;
  r.latency_p99_us = h.latency_p99_us;
  r.latency_max_us = h.latency_max_us;
  r.alarms = h.alarms;
  r.status = h.status;
  return r;
}

}  // namespace armtrack::recorder
