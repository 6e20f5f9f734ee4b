// Batch MAP smoother (see map_smoother.hpp): one Ceres problem over the whole session.
#include <armtrack/estimator/arm_model.hpp>
#include <armtrack/estimator/camera.hpp>
#include <armtrack/estimator/inertial.hpp>
#include <armtrack/estimator/map_smoother.hpp>
#include <armtrack/estimator/residuals/diagonal_prior.hpp>
#include <armtrack/estimator/residuals/inertial_residual.hpp>
#include <armtrack/estimator/residuals/length_residual.hpp>
#include <armtrack/estimator/residuals/orientation_process_residual.hpp>
#include <armtrack/estimator/residuals/pixel_residual.hpp>

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>

namespace armtrack::est {
namespace {

using Vec3 = Eigen::Vector3d;

struct Unknowns {
  std::vector<double> pv, eps;
  double bias[3] = {0, 0, 0};
  double td = 0.0;
  double* pv_at(std::size_t k) { return pv.data() + 6 * k; }
  double* eps_at(std::size_t k) { return eps.data() + 3 * k; }
};

// Index of the last node at or before time t (clamped to the nodes).
std::size_t node_before(const std::vector<ImuMeasurement>& imu, std::size_t first, std::size_t n, double t) {
  const auto begin = imu.begin() + static_cast<long>(first), end = begin + static_cast<long>(n);
  auto it = std::upper_bound(begin, end, t, [](double tt, const ImuMeasurement& m) { return tt < m.t; });
  if (it == begin) return 0;
  return static_cast<std::size_t>(std::distance(begin, it) - 1);
}

}  // namespace

MapSmootherResult map_smooth(const std::vector<ImuMeasurement>& imu, std::size_t first_imu,
                             const std::vector<PixelDetection>& detections, const CameraModel& camera,
                             const Subject& subject, const EkfOptions& ekf, const MapSmootherOptions& options,
                             double td_start_s, std::vector<ArmEstimate>& estimates) {
  MapSmootherResult result;
  const std::size_t n = estimates.size();
  if (n < 2 || first_imu + n > imu.size()) return result;
  Unknowns u;
  u.pv.resize(6 * n);
  u.eps.assign(3 * n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::Map<Vec3>(u.pv_at(k)) = estimates[k].p_wrist_W;
    Eigen::Map<Vec3>(u.pv_at(k) + 3) = estimates[k].v_wrist_W;
  }
  const bool estimate_td = ekf.estimate_time_offset && options.estimate_time_offset;
  u.td = td_start_s;
  std::vector<Vec3> a_meas(n), u_W(n);
  for (std::size_t k = 0; k < n; ++k) {
    a_meas[k] = world_acceleration(imu[first_imu + k]);  // eq. (6)
    u_W[k] = imu[first_imu + k].q_W_B * Vec3(subject.forearm_length, 0.0, 0.0);
  }
  const double q = ekf.accel_noise_mps2 * ekf.accel_noise_mps2 / ekf.imu_rate_hz;
  const Vec3 sigma_e(ekf.orient_sigma_horizontal_rad, ekf.orient_sigma_horizontal_rad,
                     ekf.orient_sigma_vertical_rad);
  const double sigma_px = ekf.pixel_sigma_px;
  int total_iterations = 0;
  const int passes = std::max(1, options.passes);
  for (int pass = 0; pass < passes; ++pass) {
    const double f = passes == 1 ? 1.0 : static_cast<double>(pass) / (passes - 1);
    const double sigma_c = std::max(options.constraint_sigma_m, options.constraint_sigma_start_m) *
                           std::pow(options.constraint_sigma_m / std::max(options.constraint_sigma_m,
                                                                          options.constraint_sigma_start_m),
                                    f);
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    for (std::size_t k = 0; k + 1 < n; ++k) {
      const double dt = imu[first_imu + k + 1].t - imu[first_imu + k].t;
      const Vec3 a_mean = 0.5 * (a_meas[k] + a_meas[k + 1]);  // linear between samples (see tracker_core.cpp)
      InertialIncrement inc;
      inc.add(dt, a_mean, a_mean - gravity_W());
      problem.AddResidualBlock(InertialResidual::Create(inc, q), nullptr, u.pv_at(k), u.pv_at(k + 1),
                               u.eps_at(k), u.bias);
      if (ekf.estimate_orientation_error)
        problem.AddResidualBlock(OrientationProcessResidual::Create(dt, ekf.orient_tau_s, sigma_e), nullptr,
                                 u.eps_at(k), u.eps_at(k + 1));
    }
    for (std::size_t k = 0; k < n; ++k)
      problem.AddResidualBlock(
          LengthResidual::Create(u_W[k], subject.p_shoulder_W, subject.upper_arm_length, sigma_c), nullptr,
          u.pv_at(k), u.eps_at(k));
    const double gate = pass == 0 ? options.gate_px : std::min(options.gate_px, 6.0 * sigma_px);
    int pixels = 0;
    for (const auto& det : detections) {
      if (!det.uv_px) continue;
      const double t_seen = det.t + u.td;
      if (t_seen < imu[first_imu].t || t_seen > imu[first_imu + n - 1].t + 0.1) continue;
      const std::size_t k = node_before(imu, first_imu, n, t_seen);
      const double s = det.t - imu[first_imu + k].t;
      auto* cost = new PixelResidual(camera, *det.uv_px, sigma_px, s, a_meas[k]);
      double r[2];
      const double* params[2] = {u.pv_at(k), &u.td};
      if (!cost->Evaluate(params, r, nullptr) || std::hypot(r[0], r[1]) * sigma_px > gate) {
        delete cost;  // eq. (23)'s role: far from the trajectory, a wild detection
        continue;
      }
      problem.AddResidualBlock(cost, new ceres::HuberLoss(options.robust_scale), u.pv_at(k), &u.td);
      ++pixels;
    }
    if (pixels < 3) return result;
    if (ekf.estimate_orientation_error) {
      problem.AddResidualBlock(new DiagonalPrior(Eigen::Vector3d::Zero(), sigma_e), nullptr, u.eps_at(0));
    } else {
      for (std::size_t k = 0; k < n; ++k) problem.SetParameterBlockConstant(u.eps_at(k));
    }
    if (ekf.estimate_bias)
      problem.AddResidualBlock(
          new DiagonalPrior(Eigen::Vector3d::Zero(), Vec3::Constant(ekf.bias_sigma_mps2)), nullptr, u.bias);
    else
      problem.SetParameterBlockConstant(u.bias);
    if (estimate_td)
      problem.AddResidualBlock(
          new DiagonalPrior(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, ekf.time_offset_sigma0_s)),
          nullptr, &u.td);
    else
      problem.SetParameterBlockConstant(&u.td);
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    so.max_num_iterations = options.max_iterations;
    so.logging_type = ceres::SILENT;
    so.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    total_iterations += static_cast<int>(summary.iterations.size());
    result.final_cost = summary.final_cost;
    if (!summary.IsSolutionUsable()) return result;
  }
  if (!std::all_of(u.pv.begin(), u.pv.end(), [](double v) { return std::isfinite(v); }) ||
      !std::all_of(u.eps.begin(), u.eps.end(), [](double v) { return std::isfinite(v); }))
    return result;
  for (std::size_t k = 0; k < n; ++k) {
    ArmEstimate& e = estimates[k];
    StateVector x = StateVector::Zero();
    x.segment<6>(kIdxP) = Eigen::Map<const Eigen::Matrix<double, 6, 1>>(u.pv_at(k));
    x.segment<3>(kIdxE) = Eigen::Map<const Vec3>(u.eps_at(k));
    e.p_wrist_W = x.segment<3>(kIdxP);
    e.v_wrist_W = x.segment<3>(kIdxV);
    e.p_elbow_W = elbow_estimate(subject, imu[first_imu + k].q_W_B, x);
    e.angles = joint_angles(subject, e.p_shoulder_W, e.p_elbow_W, e.p_wrist_W);
    e.constraint_residual_m = upper_arm_residual(subject, imu[first_imu + k].q_W_B, x, nullptr);
  }
  result.usable = true;
  result.iterations = total_iterations;
  result.time_offset_s = u.td;
  result.bias_W = Eigen::Map<const Vec3>(u.bias);
  return result;
}

}  // namespace armtrack::est
