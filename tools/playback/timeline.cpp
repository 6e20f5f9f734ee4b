#include "timeline.hpp"

#include <armtrack/live/convert.hpp>

#include <algorithm>

namespace armtrack::playback {
namespace {

armtrack_msg_Vec3 v(const store::Vec3& x) { return {x[0], x[1], x[2]}; }

}  // namespace

std::vector<Event> make_timeline(const store::SessionData& d, const TimelineOptions& o) {
  const auto& meta = d.session.meta;
  std::vector<Event> ev;
  auto in = [&](std::int64_t t) { return t >= o.from_ns && t <= o.to_ns; };
  auto when = [](std::int64_t recv, std::int64_t meas) { return recv > 0 ? std::max(recv, meas) : meas; };
  if (o.imu)
    for (const auto& r : d.imu) {
      if (!in(r.t_meas_ns)) continue;
      armtrack_msg_ImuSample s{};
      live::set_text(s.patient_id, meta.patient_id);
      live::set_text(s.session_id, meta.session_id);
      s.sensor_id = r.sensor_id;
      s.sequence_number = r.sequence_number;
      s.t_meas_ns = r.t_meas_ns;
      s.q_W_B = {r.q_W_B[0], r.q_W_B[1], r.q_W_B[2], r.q_W_B[3]};
      s.f_B = v(r.f_B);
      s.omega_B = v(r.omega_B);
      s.m_B = v(r.m_B);
      s.has_magnetometer = r.has_magnetometer;
      s.flags = r.flags;
      ev.push_back({when(r.t_recv_ns, r.t_meas_ns), s});
    }
  if (o.detections)
    for (const auto& r : d.detections) {
      if (!in(r.t_exposure_ns)) continue;
      armtrack_msg_Detection s{};
      live::set_text(s.patient_id, meta.patient_id);
      live::set_text(s.session_id, meta.session_id);
      s.camera_id = r.camera_id;
      s.frame_number = r.frame_number;
      s.t_exposure_ns = r.t_exposure_ns;
      s.exposure_duration_ns = r.exposure_duration_ns;
      s.state = static_cast<armtrack_msg_DetectionState>(r.state);
      s.u_px = r.u_px;
      s.v_px = r.v_px;
      s.blob_area_px = r.blob_area_px;
      s.ellipse_major_px = r.ellipse_major_px;
      s.ellipse_minor_px = r.ellipse_minor_px;
      s.ellipse_angle_deg = r.ellipse_angle_deg;
      s.confidence = r.confidence;
      ev.push_back({when(r.t_recv_ns, r.t_exposure_ns), s});
    }
  if (o.arm_states)
    for (const auto& r : d.states) {
      if (!in(r.t_meas_ns)) continue;
      armtrack_msg_ArmState s{};
      live::set_text(s.patient_id, meta.patient_id);
      live::set_text(s.session_id, meta.session_id);
      s.sequence_number = r.sequence_number;
      s.t_meas_ns = r.t_meas_ns;
      s.t_input_source_ns = r.t_input_source_ns;
      s.p_wrist_W = v(r.p_wrist_W);
      s.p_elbow_W = v(r.p_elbow_W);
      s.p_shoulder_W = v(r.p_shoulder_W);
      s.v_wrist_W = v(r.v_wrist_W);
      for (std::size_t i = 0; i < 9; ++i) {
        s.cov_wrist_W[i] = r.cov_wrist_W[i];
        s.cov_elbow_W[i] = r.cov_elbow_W[i];
      }
      // The recorded live track, or the fixed-lag one (the fusion node's, recorded as "lagged").
      s.track = o.lag_s >= 0.0 ? armtrack_msg_TRACK_LAGGED : armtrack_msg_TRACK_CAUSAL;
      s.lag_s = std::max(o.lag_s, 0.0);
      s.elbow_flexion_deg = r.elbow_flexion_deg;
      s.shoulder_elevation_deg = r.shoulder_elevation_deg;
      s.shoulder_plane_deg = r.shoulder_plane_deg;
      s.shoulder_rotation_deg = r.shoulder_rotation_deg;
      s.method = static_cast<armtrack_msg_EstimationMethod>(r.method);
      s.flags = r.flags | store::kArmPlayback;
      s.constraint_residual_m = r.constraint_residual_m;
      ev.push_back({when(r.t_recv_ns, r.t_meas_ns), s});
    }
  std::stable_sort(ev.begin(), ev.end(),
                   [](const Event& a, const Event& b) { return a.t_schedule_ns < b.t_schedule_ns; });
  return ev;
}

void shift(Message& m, std::int64_t dt) {
  if (auto* i = std::get_if<armtrack_msg_ImuSample>(&m)) i->t_meas_ns += dt;
  if (auto* d = std::get_if<armtrack_msg_Detection>(&m)) d->t_exposure_ns += dt;
  if (auto* a = std::get_if<armtrack_msg_ArmState>(&m)) a->t_meas_ns += dt;
}

}  // namespace armtrack::playback
