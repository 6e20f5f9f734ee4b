#include <armtrack/estimator/camera.hpp>
#include <armtrack/vision/wrist_gate.hpp>

#include <algorithm>
#include <cmath>

namespace armtrack::vision {

WristPrior wrist_prior(const est::ArmEstimate& e) {
  WristPrior p;
  p.t_s = e.t;
  p.p_wrist_W = e.p_wrist_W;
  p.v_wrist_W = e.v_wrist_W;
  p.cov_wrist_W = e.cov_wrist_W;
  p.ambiguous = e.ambiguous;
  return p;
}

double ImageGate::mahalanobis2(const cv::Point2d& p_px) const {
  const cv::Vec2d d(p_px.x - centre_px.x, p_px.y - centre_px.y);
  return (d.t() * cov_px2.inv() * d)(0);
}

cv::RotatedRect ImageGate::ellipse() const {
  cv::Mat values, vectors;
  cv::eigen(cv::Mat(cov_px2), values, vectors);  // descending
  const double a = 2.0 * std::sqrt(std::max(values.at<double>(0), 0.0) * chi2);
  const double b = 2.0 * std::sqrt(std::max(values.at<double>(1), 0.0) * chi2);
  const double angle = std::atan2(vectors.at<double>(0, 1), vectors.at<double>(0, 0)) * 180.0 / CV_PI;
  return cv::RotatedRect(cv::Point2f(static_cast<float>(centre_px.x), static_cast<float>(centre_px.y)),
                         cv::Size2f(static_cast<float>(a), static_cast<float>(b)), static_cast<float>(angle));
}

std::optional<ImageGate> project_gate(const est::CameraModel& camera, const WristPrior& prior,
                                      double t_frame_s, const WristGateOptions& options) {
  const double dt = t_frame_s - prior.t_s;
  if (!(std::abs(dt) <= options.max_age_s)) return std::nullopt;
  // Constant velocity to the exposure time; the covariance grows by what the velocity's error and
  // the wrist's acceleration can add over dt, and is floored (a filter's covariance is its own
  // opinion of itself).
  const Eigen::Vector3d p_W = prior.p_wrist_W + prior.v_wrist_W * dt;
  Eigen::Matrix3d P = 0.5 * (prior.cov_wrist_W + prior.cov_wrist_W.transpose());
  const double spread = std::hypot(options.velocity_sigma_m_s * dt, 0.5 * options.accel_m_s2 * dt * dt);
  P += spread * spread * Eigen::Matrix3d::Identity();
  const double floor = options.min_sigma_m * options.min_sigma_m;
  for (int i = 0; i < 3; ++i) P(i, i) = std::max(P(i, i), floor);
  if (prior.ambiguous) P *= options.ambiguous_scale * options.ambiguous_scale;
  Eigen::Matrix<double, 2, 3> J;
  const auto uv = est::project(camera, p_W, &J);
  if (!uv || !P.allFinite()) return std::nullopt;
  const Eigen::Matrix2d S =
      J * P * J.transpose() + options.pixel_sigma_px * options.pixel_sigma_px * Eigen::Matrix2d::Identity();
  ImageGate g;
  g.centre_px = cv::Point2d(uv->x(), uv->y());
  g.cov_px2 = cv::Matx22d(S(0, 0), S(0, 1), S(1, 0), S(1, 1));
  g.chi2 = options.chi2;
  g.trusted = !prior.ambiguous;
  return g;
}

const WristPrior* prior_for(const std::vector<WristPrior>& priors, double t_s, double max_age_s) {
  auto it = std::upper_bound(priors.begin(), priors.end(), t_s,
                             [](double t, const WristPrior& p) { return t < p.t_s; });
  const WristPrior* p = it != priors.begin() ? &*(it - 1) : (it != priors.end() ? &*it : nullptr);
  if (!p || std::abs(p->t_s - t_s) > max_age_s) return nullptr;
  return p;
}

double max_wrist_speed_px_s(const est::CameraModel& camera, const est::Subject& subject, double speed_m_s) {
  const double shoulder_depth = (camera.R_cw * subject.p_shoulder_W + camera.t_cw).z();
  const double nearest = std::max(shoulder_depth - subject.upper_arm_length - subject.forearm_length, 0.3);
  return speed_m_s * std::max(camera.K(0, 0), camera.K(1, 1)) / nearest;
}

}  // namespace armtrack::vision
