// Deterministic fusion method (paper section 6.1).
#include <armtrack/estimator/arm_model.hpp>
#include <armtrack/estimator/deterministic.hpp>
#include <armtrack/estimator/ekf.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace armtrack::est {
namespace {
constexpr double kDegToRad = std::numbers::pi / 180.0;
}

RaySphereHits intersect_ray_sphere(const Ray& ray, const Eigen::Vector3d& center_W, double radius_m,
                                   double epsilon_m) {
  // |o + l d - c|^2 = r^2 with |d| = 1: l^2 + 2 l d.(o - c) + |o - c|^2 - r^2 = 0 (eq. 10-11).
  RaySphereHits hits;
  const Eigen::Vector3d oc = ray.origin_W - center_W;
  const double l_closest = -ray.dir_W.dot(oc);
  const double dist2 = (oc + l_closest * ray.dir_W).squaredNorm();  // D^2, squared ray-centre distance
  const double disc = radius_m * radius_m - dist2;
  if (disc < 0.0) {
    if (std::sqrt(dist2) <= radius_m + epsilon_m && l_closest >= 0.0) {  // eq. (12)
      hits.count = 1;
      hits.lambda[0] = l_closest;
      hits.within_epsilon = true;
    }
    return hits;
  }
  const double half = std::sqrt(disc);
  for (const double l : {l_closest - half, l_closest + half}) {
    if (l >= 0.0) hits.lambda[hits.count++] = l;
  }
  return hits;
}

double DeterministicSolver::root_cost(const Subject& subject, const Eigen::Quaterniond& q_W_B,
                                      const Eigen::Vector3d& p_elbow_W, const Eigen::Vector3d& p_wrist_W,
                                      double t) const {
  // Hinge constraint (Fig. 8-9): the forearm in the sensor's XOZ plane, flexion within range.
  const Eigen::Vector3d f_B = q_W_B.conjugate() * (p_wrist_W - p_elbow_W);
  const double plane = f_B.y() / options_.plane_sigma_m;
  const double alpha_deg = hinge_angle_B(subject.side, f_B) / kDegToRad;
  const double lo = -options_.hinge_tolerance_deg,
               hi = options_.max_flexion_deg + options_.hinge_tolerance_deg;
  const double outside = alpha_deg < lo ? lo - alpha_deg : (alpha_deg > hi ? alpha_deg - hi : 0.0);
  double cost = plane * plane + outside * outside;  // 1 deg outside the range costs like 1 sigma
  // Motion smoothness: distance from the wrist predicted at constant velocity from the last fixes.
  if (last_) {
    Eigen::Vector3d predicted = last_->p_wrist_W;
    if (before_last_ && last_->t > before_last_->t) {
      predicted +=
          (last_->p_wrist_W - before_last_->p_wrist_W) * (t - last_->t) / (last_->t - before_last_->t);
    }
    const double jump = (p_wrist_W - predicted).norm() / options_.smoothness_sigma_m;
    cost += jump * jump;
  }
  return cost;
}

void DeterministicSolver::set_covariances(const CameraModel& camera, const Subject& subject,
                                          const Eigen::Quaterniond& q_W_B, const Ray& ray,
                                          DeterministicFix& fix) const {
  // Elbow, eq. (8): e = s + R a, a = (L1, 0, 0); a small rotation error dtheta moves it by
  // -[R a]x dtheta.
  const double s_th = options_.orientation_sigma_rad;
  const Eigen::Matrix3d Ja = skew(q_W_B * Eigen::Vector3d(subject.upper_arm_length, 0.0, 0.0));
  fix.cov_elbow_W = s_th * s_th * Ja * Ja.transpose();
  // Wrist w = o + lambda d on |w - e| = L2 (eq. 9-11). With r = w - e, implicit differentiation of
  // |o + lambda d - e|^2 = L2^2 gives dlambda = (r.de - lambda r.dd) / (r.d), so
  //   dw = d r^T / (r.d) de + lambda (I - d r^T / (r.d)) dd,
  // dd the ray's direction error from the pixel noise (sigma_px / f per lateral axis). Near the
  // tangent r.d -> 0 and the depth is unbounded: the denominator is held at 5 % of L2 (about 3 deg).
  const Eigen::Vector3d d = ray.dir_W, r = fix.p_wrist_W - fix.p_elbow_W;
  const double lambda = (fix.p_wrist_W - ray.origin_W).dot(d);
  double rd = r.dot(d);
  const double floor = 0.05 * subject.forearm_length;
  if (std::abs(rd) < floor) rd = rd < 0.0 ? -floor : floor;
  const Eigen::Matrix3d Je = d * r.transpose() / rd;
  const Eigen::Matrix3d Jd = lambda * (Eigen::Matrix3d::Identity() - Je);
  const double s_d = options_.pixel_sigma_px / camera.K(0, 0);
  const Eigen::Matrix3d C_dd = s_d * s_d * (Eigen::Matrix3d::Identity() - d * d.transpose());
  const Eigen::Matrix3d C = Je * fix.cov_elbow_W * Je.transpose() + Jd * C_dd * Jd.transpose();
  fix.cov_wrist_W = 0.5 * (C + C.transpose());
}

std::optional<DeterministicFix> DeterministicSolver::solve(const CameraModel& camera, const Subject& subject,
                                                           const Eigen::Quaterniond& q_W_B,
                                                           const Eigen::Vector2d& uv_px, double t) {
  DeterministicFix fix;
  fix.t = t;
  fix.p_elbow_W = elbow_from_upper_arm_imu(subject, q_W_B);  // eq. (8)
  const Ray ray = back_project(camera, uv_px);               // eq. (9-10)
  const RaySphereHits hits =
      intersect_ray_sphere(ray, fix.p_elbow_W, subject.forearm_length, options_.epsilon_m);
  fix.roots = hits.count;
  fix.within_epsilon = hits.within_epsilon;
  bool filtered_fix = false;  // the wrist is the flexion filter's (on the hinge's arc, not on the ray)
  if (hits.count == 0) {
    // eq. (12) not met: the previous frame's wrist, carried by the current orientation.
    const auto carried = wrist_between_frames(subject, q_W_B, last_ ? last_->t : t);
    if (!carried) return std::nullopt;
    fix.p_wrist_W = *carried;
    fix.alpha_rad = last_->alpha_rad;
  } else {
    const bool filtered = options_.flexion_accel_density > 0.0 && flexion_.has_value();
    const Flexion pred = filtered ? predicted_flexion(t) : Flexion{};
    double best = 0.0;
    for (int i = 0; i < hits.count; ++i) {
      const Eigen::Vector3d w = ray.origin_W + hits.lambda[i] * ray.dir_W;
      double cost = root_cost(subject, q_W_B, fix.p_elbow_W, w, t);
      if (filtered) {
        // Continuity of the hinge angle: the root's alpha against the filter's prediction.
        const double a = hinge_angle_B(subject.side, q_W_B.conjugate() * (w - fix.p_elbow_W));
        cost += (a - pred.x(0)) * (a - pred.x(0)) / (pred.P(0, 0) + 0.05 * 0.05);
      }
      if (i == 0 || cost < best) {
        best = cost;
        fix.p_wrist_W = w;
      }
    }
    fix.alpha_rad = hinge_angle_B(subject.side, q_W_B.conjugate() * (fix.p_wrist_W - fix.p_elbow_W));
    if (options_.flexion_accel_density > 0.0) {
      // The frame's alpha, its std from the wrist's (pixel and orientation errors over the forearm).
      set_covariances(camera, subject, q_W_B, ray, fix);
      const double s_a = std::max(options_.min_flexion_sigma_rad,
                                  std::sqrt(fix.cov_wrist_W.trace()) / subject.forearm_length);
      if (!filtered) {
        flexion_ = Flexion{t, {fix.alpha_rad, 0.0}, Eigen::Vector2d(s_a * s_a, 1.0).asDiagonal()};
      } else {
        Flexion f = pred;
        const Eigen::Vector2d K = f.P.col(0) / (f.P(0, 0) + s_a * s_a);
        f.x += K * (fix.alpha_rad - f.x(0));
        f.P -= K * f.P.row(0);
        flexion_ = f;
        fix.alpha_rad = f.x(0);
        fix.p_wrist_W =
            fix.p_elbow_W + subject.forearm_length * (q_W_B * forearm_direction_B(subject.side, f.x(0)));
        filtered_fix = true;
      }
    }
  }
  set_covariances(camera, subject, q_W_B, ray, fix);
  if (filtered_fix) {
    // The filtered wrist: the elbow's error plus the filtered alpha's along the forearm's arc.
    constexpr double h = 1e-4;
    const Eigen::Vector3d J = subject.forearm_length *
                              (q_W_B * (forearm_direction_B(subject.side, flexion_->x(0) + h) -
                                        forearm_direction_B(subject.side, flexion_->x(0) - h))) /
                              (2.0 * h);
    fix.cov_wrist_W = fix.cov_elbow_W + flexion_->P(0, 0) * J * J.transpose();
  }
  before_last_ = last_;
  last_ = fix;
  return fix;
}

DeterministicSolver::Flexion DeterministicSolver::predicted_flexion(double t) const {
  // Constant rate with white angular acceleration (density q): F = [1 dt; 0 1],
  // Q = q [dt^3/3 dt^2/2; dt^2/2 dt].
  Flexion f = *flexion_;
  const double dt = std::max(0.0, t - f.t), q = options_.flexion_accel_density;
  Eigen::Matrix2d F;
  F << 1.0, dt, 0.0, 1.0;
  Eigen::Matrix2d Q;
  Q << dt * dt * dt / 3.0, dt * dt / 2.0, dt * dt / 2.0, dt;
  f.x = F * f.x;
  f.P = F * f.P * F.transpose() + q * Q;
  f.t = t;
  return f;
}

std::optional<Eigen::Vector3d> DeterministicSolver::wrist_between_frames(const Subject& subject,
                                                                         const Eigen::Quaterniond& q_W_B,
                                                                         double t) const {
  if (!last_) return std::nullopt;
  // The hinge angle extrapolated at the rate of the last two frames (at most one frame ahead).
  double alpha = last_->alpha_rad;
  if (flexion_ && options_.flexion_accel_density > 0.0 && t > last_->t) {
    // The filter's rate (at most one frame ahead, as below).
    const double ahead = before_last_ && last_->t > before_last_->t ? last_->t - before_last_->t : 0.04;
    alpha = flexion_->x(0) + flexion_->x(1) * std::min(t - flexion_->t, ahead);
  } else if (before_last_ && last_->t > before_last_->t && t > last_->t) {
    const double rate = (last_->alpha_rad - before_last_->alpha_rad) / (last_->t - before_last_->t);
    alpha += rate * std::min(t - last_->t, last_->t - before_last_->t);
  }
  return elbow_from_upper_arm_imu(subject, q_W_B) +
         subject.forearm_length * (q_W_B * forearm_direction_B(subject.side, alpha));
}

}  // namespace armtrack::est
