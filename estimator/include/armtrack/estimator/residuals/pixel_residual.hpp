#pragma once
// Reprojection (eq. 25) of a detection at a node of a trajectory, shared by the batch and the fixed-lag
// smoothers: the band was seen at stamp + td on the IMU clock, tau = stamp + td - t_node after the node,
//   p_seen = p + v tau + a tau^2 / 2  (a: the measured acceleration over [t_node, t_seen]),
//   r = (proj(p_seen) - z) / sigma_px,  dr/dp = J / sigma,  dr/dv = J tau / sigma,
//   dr/dtd = J (v + a tau) / sigma,     J = d proj / d p_seen (camera.cpp, eq. 7).
// Parameter blocks: (p, v) (6) and td (1). Evaluate fails behind the camera (LM shrinks its step).
#include <armtrack/estimator/camera.hpp>

#include <ceres/ceres.h>

namespace armtrack::est {

class PixelResidual : public ceres::SizedCostFunction<2, 6, 1> {
 public:
  /// stamp_minus_t_node: the detection's stamp minus the node's time, s; a_W: m/s^2.
  PixelResidual(const CameraModel& camera, const Eigen::Vector2d& uv_px, double sigma_px,
                double stamp_minus_t_node, const Eigen::Vector3d& a_W)
      : camera_(camera), uv_(uv_px), inv_(1.0 / sigma_px), s_(stamp_minus_t_node), a_(a_W) {}
  static ceres::CostFunction* Create(const CameraModel& camera, const Eigen::Vector2d& uv_px, double sigma_px,
                                     double stamp_minus_t_node, const Eigen::Vector3d& a_W) {
    return new PixelResidual(camera, uv_px, sigma_px, stamp_minus_t_node, a_W);
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector3d> p(x[0]), v(x[0] + 3);
    const double tau = s_ + x[1][0];
    Eigen::Matrix<double, 2, 3> J;
    const auto uv = project(camera_, p + v * tau + 0.5 * a_ * tau * tau, &J);
    if (!uv) return false;
    Eigen::Map<Eigen::Vector2d>{residuals} = (*uv - uv_) * inv_;
    if (jacobians == nullptr) return true;
    if (jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 2, 6, Eigen::RowMajor>> Jx(jacobians[0]);
      Jx << J * inv_, J * (tau * inv_);
    }
    if (jacobians[1]) Eigen::Map<Eigen::Vector2d>{jacobians[1]} = J * (v + a_ * tau) * inv_;
    return true;
  }

 private:
  const CameraModel& camera_;
  Eigen::Vector2d uv_;
  double inv_, s_;
  Eigen::Vector3d a_;
};

}  // namespace armtrack::est
