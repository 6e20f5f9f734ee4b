// Gyro-aided orientation: an error-state Kalman filter and its RTS smoother (orientation_filter.hpp).
#include <armtrack/estimator/orientation_filter.hpp>

#include <Eigen/Cholesky>
#include <cmath>

namespace armtrack::est {
namespace {

constexpr double kRestartInnovationRad = 0.35;  // 20 deg: the sensor's output jumped (a reset), start again

Eigen::Quaterniond exp_quat(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, w / a));
}

Eigen::Vector3d log_quat(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();
  return 2.0 * std::atan2(s, q.w()) * q.vec() / s;
}

bool usable(const ImuMeasurement& imu) {
  // A stream without gyro (all rates exactly zero) cannot aid: its orientation is passed through.
  return imu.q_W_B.coeffs().allFinite() && imu.omega_B.allFinite() && !imu.omega_B.isZero(0.0);
}

}  // namespace

OrientationMatrix OrientationFilter::transition(double dt, const Eigen::Matrix3d& F_gb) const {
  OrientationMatrix F = OrientationMatrix::Identity();
  F.block<3, 3>(0, 3) = F_gb;
  F.block<3, 3>(6, 6).diagonal().setConstant(std::exp(-dt / options_.sensor_tau_s));
  return F;
}

OrientationMatrix OrientationFilter::process_noise(double dt, double rate_rad_s) const {
  OrientationMatrix Q = OrientationMatrix::Zero();
  const double n = options_.gyro_noise_rad_s * dt, c = options_.gyro_scale_sigma * rate_rad_s * dt;
  Q.block<3, 3>(0, 0).diagonal().setConstant(n * n + c * c);
  const double w = options_.gyro_bias_walk_rad_s2;
  Q.block<3, 3>(3, 3).diagonal().setConstant(w * w * dt);
  const double phi = std::exp(-dt / options_.sensor_tau_s);
  const double h = options_.sensor_sigma_horizontal_rad, v = options_.sensor_sigma_vertical_rad;
  Q.block<3, 3>(6, 6).diagonal() = Eigen::Vector3d(h * h, h * h, v * v) * (1.0 - phi * phi);
  return Q;
}

void OrientationFilter::start(const ImuMeasurement& imu) {
  // The first sample is the nominal: its whole error (drift plus white) is the nominal's error g,
  // and the drift part of it is e, hence the correlation.
  started_ = true;
  t_ = imu.t;
  q_nom_ = imu.q_W_B.normalized();
  omega_prev_B_ = imu.omega_B;
  const double h = options_.sensor_sigma_horizontal_rad, v = options_.sensor_sigma_vertical_rad;
  const Eigen::Matrix3d Se = Eigen::Vector3d(h * h, h * h, v * v).asDiagonal();
  x_.setZero();
  P_.setZero();
  P_.block<3, 3>(0, 0) = Se + Eigen::Matrix3d::Identity() * std::pow(options_.sensor_white_rad, 2);
  P_.block<3, 3>(0, 6) = Se;
  P_.block<3, 3>(6, 0) = Se;
  P_.block<3, 3>(6, 6) = Se;
  P_.block<3, 3>(3, 3).diagonal().setConstant(std::pow(options_.gyro_bias_sigma_rad_s, 2));
  last_ = {imu.t, q_nom_, Eigen::Matrix3d::Zero(), x_, P_, true, true};
}

ImuMeasurement OrientationFilter::correct(const ImuMeasurement& imu) {
  ImuMeasurement out = imu;
  last_.filtered = false;
  if (!options_.enabled) return out;
  if (!usable(imu)) {
    started_ = false;
    return out;
  }
  const double dt = imu.t - t_;
  if (!started_ || dt > options_.max_step_s) {
    start(imu);
    return out;
  }
  if (!(dt > 0.0)) return out;
  // Prediction: the nominal turns by the bias-corrected rate over the step; the error
  // states follow F (g picks up the bias error, e relaxes).
  const Eigen::Matrix3d F_gb = -q_nom_.toRotationMatrix() * dt;
  const Eigen::Vector3d omega_B =
      (options_.rate_is_interval_mean ? imu.omega_B : 0.5 * (omega_prev_B_ + imu.omega_B)) - bias_B_;
  q_nom_ = (q_nom_ * exp_quat(omega_B * dt)).normalized();
  // F P F^T + Q by the blocks of F (identity but for g <- g + F_gb db and e <- phi e).
  const double phi = std::exp(-dt / options_.sensor_tau_s);
  x_.head<3>() += F_gb * x_.segment<3>(3);
  x_.tail<3>() *= phi;
  OrientationMatrix FP = P_;
  FP.topRows<3>() += F_gb * P_.middleRows<3>(3);
  FP.bottomRows<3>() *= phi;
  P_ = FP;
  P_.leftCols<3>() += FP.middleCols<3>(3) * F_gb.transpose();
  P_.rightCols<3>() *= phi;
  P_ += process_noise(dt, omega_B.norm());
  // Update: z = log(q_meas R_nom^T) = e - g + white, H = [-I 0 I].
  const Eigen::Vector3d z = log_quat(imu.q_W_B.normalized() * q_nom_.conjugate());
  const Eigen::Vector3d y = z - (x_.tail<3>() - x_.head<3>());
  if (y.norm() > kRestartInnovationRad) {
    start(imu);
    return out;
  }
  const double r2 = options_.sensor_white_rad * options_.sensor_white_rad;
  const Eigen::Matrix<double, 9, 3> PHt = P_.rightCols<3>() - P_.leftCols<3>();
  const Eigen::Matrix3d S = PHt.bottomRows<3>() - PHt.topRows<3>() + Eigen::Matrix3d::Identity() * r2;
  const Eigen::Matrix<double, 9, 3> K = PHt * S.inverse();
  x_ += K * y;
  P_ -= K * PHt.transpose();
  P_ = 0.5 * (P_ + P_.transpose());
  last_ = {imu.t, q_nom_, F_gb, x_, P_, false, true, omega_B.norm()};
  // Reset: the estimated g and bias error go into the nominal.
  q_nom_ = (exp_quat(-x_.head<3>()) * q_nom_).normalized();
  bias_B_ -= x_.segment<3>(3);
  x_.head<6>().setZero();
  last_.q_W_B = q_nom_;
  t_ = imu.t;
  omega_prev_B_ = imu.omega_B;
  out.q_W_B = q_nom_;
  return out;
}

void filter_orientations(std::vector<ImuMeasurement>& imu, const OrientationFilterOptions& options) {
  if (!options.enabled) return;
  OrientationFilter filter(options);
  for (auto& m : imu) m = filter.correct(m);
}

void smooth_orientations(std::vector<ImuMeasurement>& imu, const OrientationFilterOptions& options) {
  if (!options.enabled || imu.empty()) return;
  OrientationFilter filter(options);
  // Forward: each step's posterior (before the reset, relative to the predicted nominal) and the
  // nominal after the reset.
  std::vector<OrientationFilter::Step> steps(imu.size());
  for (std::size_t k = 0; k < imu.size(); ++k) {
    filter.correct(imu[k]);
    steps[k] = filter.last_step();
  }
  // Backward (RTS): s_k = x_k + C (s_{k+1} - F (x_k - r_k)), r_k the reset part (g, db) of x_k,
  // C = P_k F^T (F P_k F^T + Q)^-1. The smoothed orientation is Exp(-(s_k - x_k)_g) R_k(after reset).
  OrientationVector s_next = OrientationVector::Zero();
  bool chained = false;  // steps[k + 1] was predicted from steps[k]
  for (std::size_t k = imu.size(); k-- > 0;) {
    const OrientationFilter::Step& st = steps[k];
    if (!st.filtered) {
      chained = false;
      continue;
    }
    OrientationVector s = st.x;
    if (chained) {
      const OrientationFilter::Step& nx = steps[k + 1];
      const double dt = nx.t - st.t;
      const OrientationMatrix F = filter.transition(dt, nx.F_gb);
      OrientationVector x_reset = st.x;
      x_reset.head<6>().setZero();
      const OrientationMatrix P_pred = F * st.P * F.transpose() + filter.process_noise(dt, nx.rate_rad_s);
      const OrientationMatrix C = P_pred.ldlt().solve(F * st.P).transpose();
      s = st.x + C * (s_next - F * x_reset);
    }
    const Eigen::Vector3d d_g = (s - st.x).head<3>();
    imu[k].q_W_B = (exp_quat(-d_g) * st.q_W_B).normalized();
    s_next = s;
    chained = !st.restart;
  }
}

}  // namespace armtrack::est
