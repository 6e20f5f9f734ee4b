#pragma once
// Inertial residual (eq. 4-6) between two nodes of a trajectory, shared by the batch smoother (a node
// at every IMU sample) and the fixed-lag smoother (a node every few samples). The measured world
// acceleration a_i (eq. 6) of each sub-interval dt_i is preintegrated from zero velocity:
//   beta  = sum a_i dt_i,                 alpha = sum (beta_<i dt_i + a_i dt_i^2 / 2),
// and the true acceleration a_i + b + f_i x eps (bias b, orientation error eps leaking gravity, see
// ekf.hpp) is linear in (b, eps), so that
//   p1 = p0 + v0 T + alpha + A_e eps + b T^2 / 2,   v1 = v0 + beta + B_e eps + b T,
//   A_e = sum (B_e,<i dt_i + [f_i]x dt_i^2 / 2),   B_e = sum [f_i]x dt_i.
// The residual r = W [p1 - p0 - v0 T - alpha - A_e eps0 - b T^2/2;  v1 - v0 - beta - B_e eps0 - b T] is
// whitened by the inverse Cholesky factor W of the integrated white-acceleration noise (density q),
// Q = q [T^3/3, T^2/2; T^2/2, T] per axis. It is linear in every unknown: its Jacobians are constant.
#include <armtrack/estimator/ekf.hpp>

#include <ceres/ceres.h>
#include <Eigen/Cholesky>

namespace armtrack::est {

/// Preintegrated measured acceleration over [t0, t0 + T] (see above).
struct InertialIncrement {
  double T = 0.0;                                   ///< s
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero();  ///< displacement from rest, m
  Eigen::Vector3d beta = Eigen::Vector3d::Zero();   ///< velocity change, m/s
  Eigen::Matrix3d A_e = Eigen::Matrix3d::Zero();    ///< d alpha / d eps, m / rad
  Eigen::Matrix3d B_e = Eigen::Matrix3d::Zero();    ///< d beta / d eps, m/s / rad

  /// Appends a sub-interval dt with constant measured acceleration a_W and specific force f_W (world).
  void add(double dt, const Eigen::Vector3d& a_W, const Eigen::Vector3d& f_W) {
    const Eigen::Matrix3d Sf = skew(f_W);
    alpha += beta * dt + 0.5 * a_W * dt * dt;
    A_e += B_e * dt + 0.5 * Sf * dt * dt;
    beta += a_W * dt;
    B_e += Sf * dt;
    T += dt;
  }
  /// Mean of position and velocity at the end, from (p0, v0) at the start with bias b and error eps.
  Eigen::Matrix<double, 6, 1> predict(const Eigen::Matrix<double, 6, 1>& pv0, const Eigen::Vector3d& eps,
                                      const Eigen::Vector3d& b) const {
    Eigen::Matrix<double, 6, 1> pv1;
    pv1.head<3>() = pv0.head<3>() + pv0.tail<3>() * T + alpha + A_e * eps + 0.5 * b * T * T;
    pv1.tail<3>() = pv0.tail<3>() + beta + B_e * eps + b * T;
    return pv1;
  }
};

/// Parameter blocks: (p, v) at the start (6), (p, v) at the end (6), eps at the start (3), bias (3).
class InertialResidual : public ceres::SizedCostFunction<6, 6, 6, 3, 3> {
 public:
  /// q: white acceleration noise density, (m/s^2)^2 s (the per-sample variance / the IMU rate).
  InertialResidual(const InertialIncrement& increment, double q) : inc_(increment) {
    const double T = increment.T;
    Eigen::Matrix2d Q;
    Q << q * T * T * T / 3.0, q * T * T / 2.0, q * T * T / 2.0, q * T;
    W_ = Eigen::Matrix2d(Q.llt().matrixL()).inverse();
  }
  static ceres::CostFunction* Create(const InertialIncrement& increment, double q) {
    return new InertialResidual(increment, q);
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    using Vec3 = Eigen::Vector3d;
    const Eigen::Map<const Vec3> p0(x[0]), v0(x[0] + 3), p1(x[1]), v1(x[1] + 3), e0(x[2]), b(x[3]);
    const double T = inc_.T, h = 0.5 * T * T;
    const Vec3 dp = p1 - p0 - v0 * T - inc_.alpha - inc_.A_e * e0 - h * b;
    const Vec3 dv = v1 - v0 - inc_.beta - inc_.B_e * e0 - T * b;
    Eigen::Map<Eigen::Matrix<double, 6, 1>> r(residuals);
    r.head<3>() = W_(0, 0) * dp + W_(0, 1) * dv;
    r.tail<3>() = W_(1, 0) * dp + W_(1, 1) * dv;
    if (jacobians == nullptr) return true;
    // Raw Jacobians of (dp, dv), then the whitening.
    const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
    const auto whiten = [&](const Eigen::Matrix<double, 3, Eigen::Dynamic>& Jp,
                            const Eigen::Matrix<double, 3, Eigen::Dynamic>& Jv, double* out) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(out, 6, Jp.cols());
      J.topRows<3>() = W_(0, 0) * Jp + W_(0, 1) * Jv;
      J.bottomRows<3>() = W_(1, 0) * Jp + W_(1, 1) * Jv;
    };
    if (jacobians[0]) {
      Eigen::Matrix<double, 3, 6> Jp, Jv;
      Jp << -I, -T * I;
      Jv << Eigen::Matrix3d::Zero(), -I;
      whiten(Jp, Jv, jacobians[0]);
    }
    if (jacobians[1]) {
      Eigen::Matrix<double, 3, 6> Jp, Jv;
      Jp << I, Eigen::Matrix3d::Zero();
      Jv << Eigen::Matrix3d::Zero(), I;
      whiten(Jp, Jv, jacobians[1]);
    }
    if (jacobians[2]) whiten(-inc_.A_e, -inc_.B_e, jacobians[2]);
    if (jacobians[3]) whiten(-h * I, -T * I, jacobians[3]);
    return true;
  }

 private:
  InertialIncrement inc_;
  Eigen::Matrix2d W_;
};

}  // namespace armtrack::est
