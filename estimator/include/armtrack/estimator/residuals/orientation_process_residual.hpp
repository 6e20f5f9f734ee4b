#pragma once
// The orientation error eps (ekf.hpp) as a first-order Gauss-Markov process between two nodes dt apart,
// per axis: r = (eps1 - phi eps0) / (sigma sqrt(1 - phi^2)), phi = exp(-dt / tau), sigma its stationary
// std. Linear: dr/deps0 = -phi / s, dr/deps1 = 1 / s. Shared by the batch and fixed-lag smoothers.
#include <ceres/ceres.h>
#include <Eigen/Core>

#include <cmath>

namespace armtrack::est {

class OrientationProcessResidual : public ceres::SizedCostFunction<3, 3, 3> {
 public:
  /// dt: s; tau: correlation time, s; sigma: stationary std per world axis, rad.
  OrientationProcessResidual(double dt, double tau, const Eigen::Vector3d& sigma)
      : phi_(std::exp(-dt / tau)),
        inv_((sigma * std::sqrt(1.0 - std::exp(-2.0 * dt / tau))).cwiseInverse()) {}
  static ceres::CostFunction* Create(double dt, double tau, const Eigen::Vector3d& sigma) {
    return new OrientationProcessResidual(dt, tau, sigma);
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector3d> e0(x[0]), e1(x[1]);
    Eigen::Map<Eigen::Vector3d> r(residuals);
    r = (e1 - phi_ * e0).cwiseProduct(inv_);
    using J3 = Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>;
    if (jacobians && jacobians[0]) J3{jacobians[0]} = -phi_ * inv_.asDiagonal().toDenseMatrix();
    if (jacobians && jacobians[1]) J3{jacobians[1]} = inv_.asDiagonal().toDenseMatrix();
    return true;
  }

 private:
  double phi_;
  Eigen::Vector3d inv_;
};

}  // namespace armtrack::est
