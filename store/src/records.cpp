#include <armtrack/store/records.hpp>

#include <cmath>
#include <limits>

namespace armtrack::store {
namespace {

Eigen::Vector3d v3(const Vec3& v) { return {v[0], v[1], v[2]}; }
Vec3 a3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

double stored_precision(double x) {
  return std::isfinite(x) && std::fabs(x) <= std::numeric_limits<float>::max()
             ? static_cast<double>(static_cast<float>(x))
             : x;
}
template <std::size_t N>
void stored_precision(std::array<double, N>& v) {
  for (double& x : v) x = stored_precision(x);
}

}  // namespace

ArmStateRecord stored_precision(ArmStateRecord r) {
  stored_precision(r.p_wrist_W);
  stored_precision(r.p_elbow_W);
  stored_precision(r.p_shoulder_W);
  stored_precision(r.v_wrist_W);
  stored_precision(r.cov_wrist_W);
  stored_precision(r.cov_elbow_W);
  for (double* x : {&r.elbow_flexion_deg, &r.shoulder_elevation_deg, &r.shoulder_plane_deg,
                    &r.shoulder_rotation_deg, &r.constraint_residual_m})
    *x = stored_precision(*x);
  return r;
}

est::ArmEstimate to_estimate(const ArmStateRecord& r) {
  est::ArmEstimate e;
  e.p_wrist_W = v3(r.p_wrist_W);
  e.p_elbow_W = v3(r.p_elbow_W);
  e.p_shoulder_W = v3(r.p_shoulder_W);
  e.v_wrist_W = v3(r.v_wrist_W);
  for (int i = 0; i < 9; ++i) {
    e.cov_wrist_W(i / 3, i % 3) = r.cov_wrist_W[static_cast<std::size_t>(i)];
    e.cov_elbow_W(i / 3, i % 3) = r.cov_elbow_W[static_cast<std::size_t>(i)];
  }
  e.angles.elbow_flexion_deg = r.elbow_flexion_deg;
  e.angles.shoulder_elevation_deg = r.shoulder_elevation_deg;
  e.angles.shoulder_plane_deg = r.shoulder_plane_deg;
  e.angles.shoulder_rotation_deg = r.shoulder_rotation_deg;
  if (r.flags & kArmInertialOnly)
    e.mode = est::Mode::kInertial;
  else if (r.flags & kArmOccluded)
    e.mode = est::Mode::kOccluded;
  else if (r.method == 0)
    e.mode = est::Mode::kDeterministic;
  else
    e.mode = est::Mode::kFused;
  e.vision_used = (r.flags & kArmVisionUsed) != 0;
  e.outlier_rejected = (r.flags & kArmOutlierRejected) != 0;
  e.ambiguous = (r.flags & kArmAmbiguous) != 0;
  e.constraint_residual_m = r.constraint_residual_m;
  return e;
}

ArmStateRecord from_estimate(const est::ArmEstimate& e, std::int64_t t0_ns) {
  ArmStateRecord r;
  r.t_meas_ns = t0_ns + static_cast<std::int64_t>(std::llround(e.t * 1e9));
  r.t_recv_ns = r.t_meas_ns;
  r.p_wrist_W = a3(e.p_wrist_W);
  r.p_elbow_W = a3(e.p_elbow_W);
  r.p_shoulder_W = a3(e.p_shoulder_W);
  r.v_wrist_W = a3(e.v_wrist_W);
  for (int i = 0; i < 9; ++i) {
    r.cov_wrist_W[static_cast<std::size_t>(i)] = e.cov_wrist_W(i / 3, i % 3);
    r.cov_elbow_W[static_cast<std::size_t>(i)] = e.cov_elbow_W(i / 3, i % 3);
  }
  r.elbow_flexion_deg = e.angles.elbow_flexion_deg;
  r.shoulder_elevation_deg = e.angles.shoulder_elevation_deg;
  r.shoulder_plane_deg = e.angles.shoulder_plane_deg;
  r.shoulder_rotation_deg = e.angles.shoulder_rotation_deg;
  r.method = e.mode == est::Mode::kDeterministic ? 0 : 3;
  r.flags = (e.vision_used ? kArmVisionUsed : 0u) | (e.outlier_rejected ? kArmOutlierRejected : 0u) |
            (e.mode == est::Mode::kOccluded ? kArmOccluded : 0u) |
            (e.mode == est::Mode::kInertial ? kArmInertialOnly : 0u) | (e.ambiguous ? kArmAmbiguous : 0u);
  r.constraint_residual_m = e.constraint_residual_m;
  return r;
}

}  // namespace armtrack::store
