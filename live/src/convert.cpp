#include <armtrack/live/convert.hpp>

#include <cmath>

namespace armtrack::live {

namespace {
Eigen::Vector3d vec(const armtrack_msg_Vec3& v) { return {v.x, v.y, v.z}; }
armtrack_msg_Vec3 msg(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

template <int R, int C>
void copy_row_major(const Eigen::Matrix<double, R, C>& m, double* out) {
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) out[r * C + c] = m(r, c);
}
template <int R, int C>
Eigen::Matrix<double, R, C> row_major(const double* in) {
  Eigen::Matrix<double, R, C> m;
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) m(r, c) = in[r * C + c];
  return m;
}
}  // namespace

int64_t TimeBase::ns(double t_s) const { return t0_ns + static_cast<int64_t>(std::llround(t_s * 1e9)); }

est::ImuMeasurement to_est(const armtrack_msg_ImuSample& s, const TimeBase& base) {
  est::ImuMeasurement m;
  m.t = base.seconds(s.t_meas_ns);
  m.q_W_B = Eigen::Quaterniond(s.q_W_B.w, s.q_W_B.x, s.q_W_B.y, s.q_W_B.z);
  m.f_B = vec(s.f_B);
  m.omega_B = vec(s.omega_B);
  if (s.has_magnetometer) m.m_B = vec(s.m_B);
  return m;
}

est::PixelDetection to_est(const armtrack_msg_Detection& d, const TimeBase& base) {
  est::PixelDetection p;
  p.t = base.seconds(d.t_exposure_ns);
  if (d.state == armtrack_msg_DETECTION_OK) p.uv_px = Eigen::Vector2d(d.u_px, d.v_px);
  return p;
}

est::Subject to_est(const armtrack_msg_SubjectModel& s) {
  est::Subject out;
  out.upper_arm_length = s.upper_arm_length_m;
  out.forearm_length = s.forearm_length_m;
  out.p_shoulder_W = vec(s.p_shoulder_W);
  out.imu_segment = s.imu_segment == armtrack_msg_SEGMENT_UPPER_ARM ? est::ImuSegment::kUpperArm
                                                                    : est::ImuSegment::kForearm;
  out.side = s.side == armtrack_msg_SIDE_LEFT ? est::Side::kLeft : est::Side::kRight;
  out.forward_W = vec(s.forward_W);
  return out;
}

est::CameraModel to_est(const armtrack_msg_CameraCalibration& c) {
  est::CameraModel out;
  out.image_width = static_cast<int>(c.image_width);
  out.image_height = static_cast<int>(c.image_height);
  out.K = row_major<3, 3>(c.camera_matrix);
  out.dist = row_major<5, 1>(c.distortion);
  out.R_cw = row_major<3, 3>(c.R_cw);
  out.t_cw = row_major<3, 1>(c.t_cw);
  return out;
}

armtrack_msg_SubjectModel to_msg(const est::Subject& s) {
  armtrack_msg_SubjectModel out{};
  out.upper_arm_length_m = s.upper_arm_length;
  out.forearm_length_m = s.forearm_length;
  out.p_shoulder_W = msg(s.p_shoulder_W);
  out.imu_segment = s.imu_segment == est::ImuSegment::kUpperArm ? armtrack_msg_SEGMENT_UPPER_ARM
                                                                : armtrack_msg_SEGMENT_FOREARM;
  out.side = s.side == est::Side::kLeft ? armtrack_msg_SIDE_LEFT : armtrack_msg_SIDE_RIGHT;
  out.forward_W = msg(s.forward_W);
  return out;
}

armtrack_msg_CameraCalibration to_msg(const est::CameraModel& c, uint32_t camera_id) {
  armtrack_msg_CameraCalibration out{};
  out.camera_id = camera_id;
  out.image_width = static_cast<uint32_t>(c.image_width);
  out.image_height = static_cast<uint32_t>(c.image_height);
  copy_row_major<3, 3>(c.K, out.camera_matrix);
  copy_row_major<5, 1>(c.dist, out.distortion);
  copy_row_major<3, 3>(c.R_cw, out.R_cw);
  copy_row_major<3, 1>(c.t_cw, out.t_cw);
  return out;
}

uint32_t arm_flags(const est::ArmEstimate& e) {
  uint32_t f = 0;
  if (e.vision_used) f |= armtrack_msg_ARM_VISION_USED;
  if (e.mode == est::Mode::kOccluded) f |= armtrack_msg_ARM_OCCLUDED;
  if (e.mode == est::Mode::kInertial) f |= armtrack_msg_ARM_INERTIAL_ONLY;
  if (e.outlier_rejected) f |= armtrack_msg_ARM_OUTLIER_REJECTED;
  if (e.ambiguous) f |= armtrack_msg_ARM_AMBIGUOUS;
  return f;
}

armtrack_msg_ArmState to_msg(const est::ArmEstimate& e, armtrack_msg_ArmTrack track, double lag_s) {
  armtrack_msg_ArmState s{};
  s.track = track;
  s.lag_s = lag_s;
  s.p_wrist_W = msg(e.p_wrist_W);
  s.p_elbow_W = msg(e.p_elbow_W);
  s.p_shoulder_W = msg(e.p_shoulder_W);
  s.v_wrist_W = msg(e.v_wrist_W);
  copy_row_major<3, 3>(e.cov_wrist_W, s.cov_wrist_W);
  copy_row_major<3, 3>(e.cov_elbow_W, s.cov_elbow_W);
  s.elbow_flexion_deg = e.angles.elbow_flexion_deg;
  s.shoulder_elevation_deg = e.angles.shoulder_elevation_deg;
  s.shoulder_plane_deg = e.angles.shoulder_plane_deg;
  s.shoulder_rotation_deg = e.angles.shoulder_rotation_deg;
  s.method = e.mode == est::Mode::kDeterministic ? armtrack_msg_METHOD_DETERMINISTIC
             : e.mode == est::Mode::kInertial    ? armtrack_msg_METHOD_INERTIAL
                                                 : armtrack_msg_METHOD_EKF_LM;
  s.flags = arm_flags(e);
  s.constraint_residual_m = e.constraint_residual_m;
  return s;
}

est::ArmEstimate to_est(const armtrack_msg_ArmState& s, const TimeBase& base) {
  est::ArmEstimate e;
  e.t = base.seconds(s.t_meas_ns);
  e.p_wrist_W = vec(s.p_wrist_W);
  e.p_elbow_W = vec(s.p_elbow_W);
  e.p_shoulder_W = vec(s.p_shoulder_W);
  e.v_wrist_W = vec(s.v_wrist_W);
  e.cov_wrist_W = row_major<3, 3>(s.cov_wrist_W);
  e.cov_elbow_W = row_major<3, 3>(s.cov_elbow_W);
  e.angles = {s.elbow_flexion_deg, s.shoulder_elevation_deg, s.shoulder_plane_deg, s.shoulder_rotation_deg};
  e.mode = s.method == armtrack_msg_METHOD_DETERMINISTIC     ? est::Mode::kDeterministic
           : (s.flags & armtrack_msg_ARM_INERTIAL_ONLY) != 0 ? est::Mode::kInertial
           : (s.flags & armtrack_msg_ARM_OCCLUDED) != 0      ? est::Mode::kOccluded
                                                             : est::Mode::kFused;
  e.vision_used = (s.flags & armtrack_msg_ARM_VISION_USED) != 0;
  e.outlier_rejected = (s.flags & armtrack_msg_ARM_OUTLIER_REJECTED) != 0;
  e.ambiguous = (s.flags & armtrack_msg_ARM_AMBIGUOUS) != 0;
  e.constraint_residual_m = s.constraint_residual_m;
  return e;
}

const char* mode_text(const armtrack_msg_ArmState& s) {
  if (s.method == armtrack_msg_METHOD_DETERMINISTIC) return "deterministic";
  if (s.flags & armtrack_msg_ARM_AMBIGUOUS) return "uncertain";
  if (s.flags & armtrack_msg_ARM_INERTIAL_ONLY) return "inertial";
  if (s.flags & armtrack_msg_ARM_OCCLUDED) return "occluded";
  return "fused";
}

}  // namespace armtrack::live
