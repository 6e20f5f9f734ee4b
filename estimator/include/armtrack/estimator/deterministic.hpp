#pragma once
// Deterministic fusion method, paper section 6.1 (eq. 8-12): the elbow from the upper-arm sensor's
// orientation (eq. 8), the wrist where the camera ray of the band meets the sphere of radius L2
// about the elbow (eq. 9-11), the no-intersection case with tolerance epsilon (eq. 12), and of two
// roots the one the hinge (Fig. 8-9: forearm in the sensor's XOZ plane, flexion in [0, 150] deg) and
// the motion smoothness choose.
#include <armtrack/estimator/camera.hpp>
#include <armtrack/estimator/types.hpp>

#include <Eigen/Core>
#include <optional>

namespace armtrack::est {

/// Intersections of a ray with a sphere, as ray parameters lambda (m along dir_W), nearest first.
struct RaySphereHits {
  int count = 0;                ///< 0, 1 or 2 roots (1 also for the eq. (12) tolerance case)
  double lambda[2] = {0, 0};    ///< ray parameters of the roots
  bool within_epsilon = false;  ///< no true intersection: closest ray point taken, eq. (12)
};

/// eq. (9-12): roots of |o + lambda d - c| = r with lambda >= 0; when the ray misses the sphere by at
/// most epsilon_m the closest point of the ray is returned as the single root.
RaySphereHits intersect_ray_sphere(const Ray& ray, const Eigen::Vector3d& center_W, double radius_m,
                                   double epsilon_m);

struct DeterministicOptions {
  double epsilon_m = 0.03;            ///< eq. (12) tolerance on the forearm sphere radius, m
  double max_flexion_deg = 150.0;     ///< hinge range upper end (lower end 0), deg
  double hinge_tolerance_deg = 10.0;  ///< slack on the hinge range before a root is rejected, deg
  double plane_sigma_m = 0.03;        ///< scale of the forearm's distance from the sensor XOZ plane, m
  double smoothness_sigma_m = 0.05;   ///< scale of a root's jump from the predicted wrist, m
  double orientation_sigma_rad =
      0.02;                     ///< std of the upper-arm sensor's orientation error (covariances), rad
  double pixel_sigma_px = 4.0;  ///< std of the band's pixel (covariances), px
  /// The hinge argument over time: the wrist has one degree of freedom about the elbow, the flexion
  /// alpha, filtered across frames at constant rate with this white angular-acceleration density,
  /// rad^2/s^3 (0: off, each frame's root as it is). The roots are chosen by their alpha's distance
  /// from the prediction, and each frame's alpha is weighted by its depth's uncertainty.
  double flexion_accel_density = 200.0;
  double min_flexion_sigma_rad = 0.01;  ///< floor of a frame's alpha std, rad
};

/// One solved frame.
struct DeterministicFix {
  double t = 0.0;
  Eigen::Vector3d p_elbow_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_wrist_W = Eigen::Vector3d::Zero();
  double alpha_rad = 0.0;       ///< elbow flexion in the hinge plane
  int roots = 0;                ///< roots the sphere and ray had (0: previous wrist kept)
  bool within_epsilon = false;  ///< eq. (12) closest-point case
  Eigen::Matrix3d cov_elbow_W = Eigen::Matrix3d::Zero();  ///< first-order covariance of the elbow, m^2
  Eigen::Matrix3d cov_wrist_W = Eigen::Matrix3d::Zero();  ///< ... of the wrist (elbow and pixel errors), m^2
};

/// Stateful per-frame solver (remembers the previous fixes for the smoothness constraint).
class DeterministicSolver {
 public:
  explicit DeterministicSolver(DeterministicOptions options = {}) : options_(options) {}

  /// Solves the frame at time t from the upper-arm orientation q_W_B and the raw pixel uv_px.
  /// Returns nullopt only when there is neither an intersection nor a previous fix.
  std::optional<DeterministicFix> solve(const CameraModel& camera, const Subject& subject,
                                        const Eigen::Quaterniond& q_W_B, const Eigen::Vector2d& uv_px,
                                        double t);

  /// Wrist at time t between frames: the last flexion angle (extrapolated at its recent rate)
  /// carried by the current upper-arm orientation.
  std::optional<Eigen::Vector3d> wrist_between_frames(const Subject& subject, const Eigen::Quaterniond& q_W_B,
                                                      double t) const;

  const std::optional<DeterministicFix>& last() const { return last_; }

 private:
  void set_covariances(const CameraModel& camera, const Subject& subject, const Eigen::Quaterniond& q_W_B,
                       const Ray& ray, DeterministicFix& fix) const;
  double root_cost(const Subject& subject, const Eigen::Quaterniond& q_W_B, const Eigen::Vector3d& p_elbow_W,
                   const Eigen::Vector3d& p_wrist_W, double t) const;

  /// The flexion filter at the last fix: alpha, its rate, their covariance.
  struct Flexion {
    double t = 0.0;
    Eigen::Vector2d x = Eigen::Vector2d::Zero();
    Eigen::Matrix2d P = Eigen::Matrix2d::Identity();
  };
  Flexion predicted_flexion(double t) const;

  DeterministicOptions options_;
  std::optional<Flexion> flexion_;
  std::optional<DeterministicFix> last_;
  std::optional<DeterministicFix> before_last_;
};

}  // namespace armtrack::est
