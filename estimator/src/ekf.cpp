// The wrist EKF (paper section 6.2.2, eq. 17-19, 23), with bias and time-offset states.
#include <armtrack/estimator/arm_model.hpp>
#include <armtrack/estimator/ekf.hpp>

#include <cmath>

namespace armtrack::est {

void WristEkf::initialize(double t, const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W, double td_s) {
  state_.t = t;
  state_.x.setZero();
  state_.x.segment<3>(kIdxP) = p_W;
  state_.x.segment<3>(kIdxV) = v_W;
  state_.x(kIdxTd) = td_s;
  state_.P.setZero();
  state_.P.block<3, 3>(kIdxP, kIdxP).diagonal().setConstant(std::pow(options_.init_position_sigma_m, 2));
  state_.P.block<3, 3>(kIdxV, kIdxV).diagonal().setConstant(std::pow(options_.init_velocity_sigma_mps, 2));
  if (options_.estimate_bias) {
    state_.P.block<3, 3>(kIdxB, kIdxB).diagonal().setConstant(std::pow(options_.bias_sigma_mps2, 2));
  }
  t_init_ = t;
  td_active_ = options_.estimate_time_offset && options_.time_offset_delay_s <= 0.0;
  if (td_active_) state_.P(kIdxTd, kIdxTd) = std::pow(options_.time_offset_sigma0_s, 2);
  if (options_.estimate_orientation_error) {
    state_.P.block<3, 3>(kIdxE, kIdxE).diagonal() = orientation_variance();
  }
}

Eigen::Vector3d WristEkf::orientation_variance() const {
  const double h = options_.orient_sigma_horizontal_rad, v = options_.orient_sigma_vertical_rad;
  return {h * h, h * h, v * v};
}

Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

StateMatrix WristEkf::transition(double dt, const Eigen::Vector3d& f_W) const {
  // eq. (4-5) with a = a_meas + b + f_W x eps, first-order Gauss-Markov bias and orientation error.
  StateMatrix F = StateMatrix::Identity();
  const Eigen::Matrix3d Sf = skew(f_W);  // d(f_W x eps)/d(eps)
  F.block<3, 3>(kIdxP, kIdxE) = 0.5 * dt * dt * Sf;
  F.block<3, 3>(kIdxV, kIdxE) = dt * Sf;
  F.block<3, 3>(kIdxE, kIdxE).diagonal().setConstant(std::exp(-dt / options_.orient_tau_s));
  F.block<3, 3>(kIdxP, kIdxV).diagonal().setConstant(dt);
  F.block<3, 3>(kIdxP, kIdxB).diagonal().setConstant(0.5 * dt * dt);
  F.block<3, 3>(kIdxV, kIdxB).diagonal().setConstant(dt);
  F.block<3, 3>(kIdxB, kIdxB).diagonal().setConstant(std::exp(-dt / options_.bias_tau_s));
  return F;
}

StateMatrix WristEkf::process_noise(double dt) const {
  // White acceleration noise: the per-sample std becomes a density q = sigma^2 / rate.
  const double q = options_.accel_noise_mps2 * options_.accel_noise_mps2 / options_.imu_rate_hz;
  StateMatrix Q = StateMatrix::Zero();
  Q.block<3, 3>(kIdxP, kIdxP).diagonal().setConstant(q * dt * dt * dt / 3.0);
  Q.block<3, 3>(kIdxP, kIdxV).diagonal().setConstant(q * dt * dt / 2.0);
  Q.block<3, 3>(kIdxV, kIdxP).diagonal().setConstant(q * dt * dt / 2.0);
  Q.block<3, 3>(kIdxV, kIdxV).diagonal().setConstant(q * dt);
  if (options_.estimate_bias) {
    const double phi = std::exp(-dt / options_.bias_tau_s);
    Q.block<3, 3>(kIdxB, kIdxB)
        .diagonal()
        .setConstant(options_.bias_sigma_mps2 * options_.bias_sigma_mps2 * (1.0 - phi * phi));
  }
  if (options_.estimate_orientation_error) {
    const double phi = std::exp(-dt / options_.orient_tau_s);
    Q.block<3, 3>(kIdxE, kIdxE).diagonal() = orientation_variance() * (1.0 - phi * phi);
  }
  if (options_.estimate_time_offset && td_active_) {
    Q(kIdxTd, kIdxTd) = options_.time_offset_walk_s_per_sqrt_s * options_.time_offset_walk_s_per_sqrt_s * dt;
  }
  return Q;
}

void WristEkf::predict(const Eigen::Vector3d& a_W, double t_to) {
  const double dt = t_to - state_.t;
  if (dt <= 0.0) return;
  // eq. (18): linear in the state, the measured a_W enters as input. F P F^T by the blocks of F
  // (identity plus a few 3x3 blocks, see transition()): a tenth of the dense product's cost.
  const Eigen::Matrix3d Sf = skew(a_W - gravity_W());
  const double phi_b = std::exp(-dt / options_.bias_tau_s), phi_e = std::exp(-dt / options_.orient_tau_s);
  const auto apply_F = [&](const auto& M) {
    Eigen::Matrix<double, kStateDim, Eigen::Dynamic> out(kStateDim, M.cols());
    const double h = 0.5 * dt * dt;
    out.template middleRows<3>(kIdxP) =
        M.template middleRows<3>(kIdxP) + dt * M.template middleRows<3>(kIdxV) +
        h * M.template middleRows<3>(kIdxB) + (h * Sf) * M.template middleRows<3>(kIdxE);
    out.template middleRows<3>(kIdxV) = M.template middleRows<3>(kIdxV) +
                                        dt * M.template middleRows<3>(kIdxB) +
                                        (dt * Sf) * M.template middleRows<3>(kIdxE);
    out.template middleRows<3>(kIdxB) = phi_b * M.template middleRows<3>(kIdxB);
    out.template middleRows<3>(kIdxE) = phi_e * M.template middleRows<3>(kIdxE);
    out.row(kIdxTd) = M.row(kIdxTd);
    return out;
  };
  StateVector x = apply_F(state_.x);
  x.segment<3>(kIdxP) += 0.5 * a_W * dt * dt;
  x.segment<3>(kIdxV) += a_W * dt;
  state_.x = x;
  const StateMatrix FP = apply_F(state_.P);
  const StateMatrix FPt = FP.transpose();
  state_.P = StateMatrix(apply_F(FPt)).transpose() + process_noise(dt);
  state_.t = t_to;
  if (options_.estimate_time_offset && !td_active_ && t_to - t_init_ >= options_.time_offset_delay_s) {
    td_active_ = true;  // the velocity is known by now: release td
    state_.P(kIdxTd, kIdxTd) = std::pow(options_.time_offset_sigma0_s, 2);
  }
}

bool pixel_model(const CameraModel& camera, const StateVector& x, Eigen::Vector2d* uv_px,
                 Eigen::Matrix<double, 2, kStateDim>* H) {
  const double td = x(kIdxTd);
  const Eigen::Vector3d v = x.segment<3>(kIdxV);
  const Eigen::Vector3d p_seen = x.segment<3>(kIdxP) + v * td;  // where the band was at exposure
  Eigen::Matrix<double, 2, 3> J;
  const auto uv = project(camera, p_seen, H ? &J : nullptr);
  if (!uv) return false;
  *uv_px = *uv;
  if (H != nullptr) {
    H->setZero();
    H->block<2, 3>(0, kIdxP) = J;
    H->block<2, 3>(0, kIdxV) = J * td;
    H->col(kIdxTd) = J * v;
  }
  return true;
}

PixelInnovation WristEkf::innovation(const CameraModel& camera, const Eigen::Vector2d& uv_px,
                                     double sigma_px) const {
  PixelInnovation in;
  Eigen::Vector2d uv_pred;
  if (!pixel_model(camera, state_.x, &uv_pred, &in.H)) return in;
  in.valid = true;
  in.residual_px = uv_px - uv_pred;
  in.S = in.H * state_.P * in.H.transpose() + Eigen::Matrix2d::Identity() * sigma_px * sigma_px;
  in.nis = in.residual_px.dot(in.S.ldlt().solve(in.residual_px));  // eq. (23)
  return in;
}

void WristEkf::correct(const PixelInnovation& in, double sigma_px) {
  // eq. (19), Joseph form for a covariance that stays symmetric positive definite.
  const Eigen::Matrix<double, kStateDim, 2> K = state_.P * in.H.transpose() * in.S.inverse();
  state_.x += K * in.residual_px;
  const StateMatrix IKH = StateMatrix::Identity() - K * in.H;
  state_.P = IKH * state_.P * IKH.transpose() + K * K.transpose() * (sigma_px * sigma_px);
}

Eigen::Vector3d elbow_estimate(const Subject& subject, const Eigen::Quaterniond& q_W_B,
                               const StateVector& x) {
  const Eigen::Vector3d u_W = q_W_B * Eigen::Vector3d(subject.forearm_length, 0.0, 0.0);
  return x.segment<3>(kIdxP) - u_W + x.segment<3>(kIdxE).cross(u_W);  // eq. (16) with R_true = Exp(-eps) R
}

Eigen::Matrix3d elbow_covariance(const Subject& subject, const Eigen::Quaterniond& q_W_B,
                                 const StateMatrix& P, const EkfOptions& options) {
  const Eigen::Vector3d u_W = q_W_B * Eigen::Vector3d(subject.forearm_length, 0.0, 0.0);
  const Eigen::Matrix3d Ju = -skew(u_W);  // d(eps x u)/d(eps)
  Eigen::Matrix3d P_ee = P.block<3, 3>(kIdxE, kIdxE);
  if (P_ee.trace() <= 0.0) {
    const double h = options.orient_sigma_horizontal_rad, v = options.orient_sigma_vertical_rad;
    P_ee = Eigen::Vector3d(h * h, h * h, v * v).asDiagonal();
  }
  const Eigen::Matrix3d P_pe = P.block<3, 3>(kIdxP, kIdxE);
  const Eigen::Matrix3d C = P.block<3, 3>(kIdxP, kIdxP) + P_pe * Ju.transpose() + Ju * P_pe.transpose() +
                            Ju * P_ee * Ju.transpose();
  return 0.5 * (C + C.transpose());
}

double upper_arm_residual(const Subject& subject, const Eigen::Quaterniond& q_W_B, const StateVector& x,
                          Eigen::Matrix<double, 1, kStateDim>* H) {
  const Eigen::Vector3d d = elbow_estimate(subject, q_W_B, x) - subject.p_shoulder_W;
  const double n = std::max(d.norm(), 1e-9);
  if (H != nullptr) {
    H->setZero();
    H->block<1, 3>(0, kIdxP) = d.transpose() / n;
    const Eigen::Vector3d u_W = q_W_B * Eigen::Vector3d(subject.forearm_length, 0.0, 0.0);
    H->block<1, 3>(0, kIdxE) = -d.transpose() * skew(u_W) / n;  // d(eps x u)/d(eps) = -[u]x
  }
  return n - subject.upper_arm_length;
}

void WristEkf::correct_upper_arm_length(const Subject& subject, const Eigen::Quaterniond& q_W_B,
                                        double sigma_m) {
  Eigen::Matrix<double, 1, kStateDim> H;
  const double r = -upper_arm_residual(subject, q_W_B, state_.x, &H);  // measurement 0
  const double S = (H * state_.P * H.transpose())(0, 0) + sigma_m * sigma_m;
  const StateVector K = state_.P * H.transpose() / S;
  state_.x += K * r;
  const StateMatrix IKH = StateMatrix::Identity() - K * H;
  state_.P = IKH * state_.P * IKH.transpose() + K * K.transpose() * (sigma_m * sigma_m);
}

}  // namespace armtrack::est
