#pragma once
// Internal: the store's records as the IDL's types (idl/armtrack.idl, field for field in its order),
// for CdrOut and CdrIn alike (cdr.hpp). What the store does not keep is written as a fixed value and
// skipped on reading: the patient and session codes of each sample (they are the session's), the
// track's lag (0 causal, NaN otherwise: the store keeps no lag), NodeHealth's
// look-alike fields (0), SessionInfo's paused flag and playback clock offset (0).
#include <cmath>
#include <limits>

#include "cdr.hpp"

namespace armtrack::store::detail {

/// The IDL's ArmTrack enum.
enum class IdlTrack : std::int32_t { kCausal = 0, kLagged = 1, kSmoothed = 2 };

/// What every message of a session shares.
struct McapContext {
  std::string patient_id;
  std::string session_id;
  IdlTrack track = IdlTrack::kCausal;
};

template <class IO, class V>
void vec(IO& io, V& v) {
  for (auto& x : v) io.f64(x);
}

template <class IO, class R>
void visit(IO& io, R& r, const McapContext& c, const ImuRecord*) {
  io.fixed_str(c.patient_id);
  io.fixed_str(c.session_id);
  io.u32(r.sensor_id);
  io.u64(r.sequence_number);
  io.i64(r.t_meas_ns);
  vec(io, r.q_W_B);
  vec(io, r.f_B);
  vec(io, r.omega_B);
  vec(io, r.m_B);
  io.boolean(r.has_magnetometer);
  io.u32(r.flags);
}

template <class IO, class R>
void visit(IO& io, R& r, const McapContext& c, const DetectionRecord*) {
  io.fixed_str(c.patient_id);
  io.fixed_str(c.session_id);
  io.u32(r.camera_id);
  io.u64(r.frame_number);
  io.i64(r.t_exposure_ns);
  io.i64(r.exposure_duration_ns);
  io.enumeration(r.state);
  for (auto* x : {&r.u_px, &r.v_px, &r.blob_area_px, &r.ellipse_major_px, &r.ellipse_minor_px,
                  &r.ellipse_angle_deg, &r.confidence})
    io.f64(*x);
}

template <class IO, class R>
void visit(IO& io, R& r, const McapContext& c, const ArmStateRecord*) {
  constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
  io.fixed_str(c.patient_id);
  io.fixed_str(c.session_id);
  io.u64(r.sequence_number);
  io.i64(r.t_meas_ns);
  io.i64(r.t_input_source_ns);
  vec(io, r.p_wrist_W);
  vec(io, r.p_elbow_W);
  vec(io, r.p_shoulder_W);
  vec(io, r.v_wrist_W);
  vec(io, r.cov_wrist_W);
  io.f64(r.elbow_flexion_deg);
  io.f64(r.shoulder_elevation_deg);
  io.f64(r.shoulder_plane_deg);
  io.f64(r.shoulder_rotation_deg);
  io.i32(r.method);
  io.u32(r.flags);
  io.f64(r.constraint_residual_m);
  vec(io, r.cov_elbow_W);
  io.fixed(static_cast<std::int32_t>(c.track));
  io.fixed(c.track == IdlTrack::kCausal ? 0.0 : kUnknown);  // lag_s
}

/// The JointAngles channel: written only (the angles are ArmState's on import).
inline void write_joint_angles(CdrOut& io, const ArmStateRecord& r, const McapContext& c) {
  io.str(c.patient_id);
  io.str(c.session_id);
  io.i64(r.t_meas_ns);
  io.i32(static_cast<std::int32_t>(c.track));
  io.f64(r.elbow_flexion_deg);
  io.f64(r.shoulder_elevation_deg);
  io.f64(r.shoulder_plane_deg);
  io.f64(r.shoulder_rotation_deg);
}

template <class IO, class R>
void visit(IO& io, R& r, const McapContext& c, const HealthRecord*) {
  io.str(r.node);
  io.str(r.topic);
  io.fixed_str(c.patient_id);
  io.i64(r.t_ns);
  io.boolean(r.reader);
  io.f64(r.rate_hz);
  io.f64(r.expected_rate_hz);
  io.u64(r.samples);
  io.u64(r.deadline_missed);
  io.boolean(r.alive);
  io.u32(r.matched);
  io.u64(r.samples_lost);
  io.u64(r.samples_rejected);
  io.f64(r.latency_p50_us);
  io.f64(r.latency_p99_us);
  io.f64(r.latency_max_us);
  io.u32(r.alarms);
  io.str(r.status);
  io.fixed(std::uint32_t{0});  // lookalike_count: not stored
  for (int i = 0; i < 4; ++i) io.fixed(0.0);
}

/// Any record type above: fields(io, record, context).
template <class IO, class R>
void fields(IO& io, R& r, const McapContext& c) {
  visit(io, r, c, static_cast<const std::remove_const_t<R>*>(nullptr));
}

/// SessionInfo; `state` is the IDL's SessionState (0 OPEN: the start's message, 1 CLOSED: the end's).
template <class IO, class M>
void visit_session(IO& io, M& m, std::int32_t& state) {
  io.str(m.patient_id);
  io.str(m.session_id);
  io.i32(state);
  io.i64(m.t_start_ns);
  io.i64(m.t_end_ns);
  auto& s = m.subject;
  io.f64(s.upper_arm_length);
  io.f64(s.forearm_length);
  vec(io, s.p_shoulder_W);
  io.enumeration(s.imu_segment);
  io.enumeration(s.side);
  vec(io, s.forward_W);
  auto& k = m.camera;
  io.u32(m.camera_id);
  std::uint32_t w = static_cast<std::uint32_t>(k.image_width), h = static_cast<std::uint32_t>(k.image_height);
  io.u32(w);
  io.u32(h);
  if constexpr (!std::is_const_v<M>) {
    k.image_width = static_cast<int>(w);
    k.image_height = static_cast<int>(h);
  }
  for (int r = 0; r < 3; ++r)
    for (int i = 0; i < 3; ++i) io.f64(k.K(r, i));  // row-major
  for (int i = 0; i < 5; ++i) io.f64(k.dist(i));
  for (int r = 0; r < 3; ++r)
    for (int i = 0; i < 3; ++i) io.f64(k.R_cw(r, i));
  vec(io, k.t_cw);
  io.u32(m.imu_sensor_id);
  io.str(m.software_version);
  io.str(m.pattern);
  io.boolean(m.playback);
  io.f64(m.playback_rate);
  io.fixed(false);            // paused
  io.fixed(std::int64_t{0});  // playback_clock_offset_ns
}

}  // namespace armtrack::store::detail
