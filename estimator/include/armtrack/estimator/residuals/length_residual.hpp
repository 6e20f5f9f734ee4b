#pragma once
// Upper-arm length (eq. 24, distance form) at one node of a trajectory, shared by the batch and the
// fixed-lag smoothers (the LM refiner's upper_arm_length_residual.hpp takes the whole filter state):
//   e = p - u_W + eps x u_W (eq. 16 with the orientation error removed, u_W = R_meas (L2, 0, 0)),
//   r = (|e - s| - L1) / sigma,   dr/dp = g = (e - s)^T / (|e - s| sigma),   dr/deps = -g [u_W]x.
// Parameter blocks: (p, v) (6; v unused) and eps (3).
#include <armtrack/estimator/ekf.hpp>

#include <ceres/ceres.h>

#include <algorithm>

namespace armtrack::est {

class LengthResidual : public ceres::SizedCostFunction<1, 6, 3> {
 public:
  /// u_W: the forearm vector R_meas (L2, 0, 0) at the node, m; s_W: shoulder, m; L1, sigma: m.
  LengthResidual(const Eigen::Vector3d& u_W, const Eigen::Vector3d& s_W, double L1, double sigma)
      : u_(u_W), s_(s_W), L1_(L1), inv_(1.0 / sigma) {}
  static ceres::CostFunction* Create(const Eigen::Vector3d& u_W, const Eigen::Vector3d& s_W, double L1,
                                     double sigma) {
    return new LengthResidual(u_W, s_W, L1, sigma);
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector3d> p(x[0]), e(x[1]);
    const Eigen::Vector3d d = p - u_ + e.cross(u_) - s_;
    const double n = std::max(d.norm(), 1e-9);
    residuals[0] = (n - L1_) * inv_;
    if (jacobians == nullptr) return true;
    const Eigen::RowVector3d g = d.transpose() / n * inv_;
    if (jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 1, 6>> J(jacobians[0]);
      J << g, 0.0, 0.0, 0.0;
    }
    if (jacobians[1]) Eigen::Map<Eigen::RowVector3d>{jacobians[1]} = -g * skew(u_);
    return true;
  }

 private:
  Eigen::Vector3d u_, s_;
  double L1_, inv_;
};

}  // namespace armtrack::est
