// The covariances every estimate carries: their first-order Jacobians against numeric
// differentiation, and the tracker filling them for the wrist and the elbow.
#include <armtrack/estimator/arm_model.hpp>
#include <armtrack/estimator/deterministic.hpp>
#include <armtrack/estimator/ekf.hpp>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

namespace armtrack::est {
namespace {

Subject subject() {
  Subject s;
  s.upper_arm_length = 0.30;
  s.forearm_length = 0.26;
  s.p_shoulder_W = {0.2, 0.0, 1.05};
  return s;
}

TEST(Covariance, elbow_covariance_is_the_numeric_jacobian_of_the_elbow_through_the_state) {
  const Subject s = subject();
  const Eigen::Quaterniond q =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()));
  StateVector x = StateVector::Zero();
  x.segment<3>(kIdxP) << 0.35, 0.4, 0.9;
  x.segment<3>(kIdxE) << 0.01, -0.02, 0.03;
  // A full covariance with correlations between position and orientation error.
  Eigen::Matrix<double, kStateDim, kStateDim> A =
      Eigen::Matrix<double, kStateDim, kStateDim>::Random() * 0.01;
  const StateMatrix P = A * A.transpose() + StateMatrix::Identity() * 1e-6;
  Eigen::Matrix<double, 3, kStateDim> J;
  const double h = 1e-7;
  for (int i = 0; i < kStateDim; ++i) {
    StateVector a = x, b = x;
    a(i) += h;
    b(i) -= h;
    J.col(i) = (elbow_estimate(s, q, a) - elbow_estimate(s, q, b)) / (2 * h);
  }
  const Eigen::Matrix3d numeric = J * P * J.transpose();
  EXPECT_LT((elbow_covariance(s, q, P, EkfOptions{}) - numeric).norm(), 1e-9 * numeric.norm());
}

TEST(Covariance, elbow_covariance_uses_the_orientation_model_when_eps_is_not_estimated) {
  const Subject s = subject();
  StateMatrix P = StateMatrix::Zero();
  P.block<3, 3>(kIdxP, kIdxP) = Eigen::Matrix3d::Identity() * 1e-4;
  EkfOptions o;
  const Eigen::Matrix3d C = elbow_covariance(s, Eigen::Quaterniond::Identity(), P, o);
  // u along world x: heading error (about z) moves the elbow along y by L2 * sigma_vertical.
  EXPECT_NEAR(C(1, 1), 1e-4 + std::pow(s.forearm_length * o.orient_sigma_vertical_rad, 2), 1e-12);
  EXPECT_NEAR(C(0, 0), 1e-4, 1e-12);
}

// The deterministic method's wrist: a ray from the camera meets the forearm sphere about the elbow.
TEST(Covariance, deterministic_wrist_covariance_matches_monte_carlo_of_its_inputs) {
  const Subject s = subject();
  CameraModel camera;
  camera.K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
  // Camera 2 m in front (along +y), looking back at the subject (z_C = -y_W).
  camera.R_cw << 1, 0, 0, 0, 0, -1, 0, -1, 0;
  camera.t_cw = -camera.R_cw * Eigen::Vector3d(0.2, 2.0, 1.0);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(-1.2, Eigen::Vector3d::UnitX()));  // upper arm forward-down
  const Eigen::Vector3d elbow = elbow_from_upper_arm_imu(s, q);
  const Eigen::Vector3d wrist = elbow + s.forearm_length * (q * forearm_direction_B(s.side, 1.0));
  const Eigen::Vector2d uv = *project(camera, wrist);
  DeterministicOptions o;
  DeterministicSolver solver(o);
  const auto fix = solver.solve(camera, s, q, uv, 0.0);
  ASSERT_TRUE(fix);
  ASSERT_LT((fix->p_wrist_W - wrist).norm(), 1e-6);
  // Monte Carlo of the two error sources the covariance models: the orientation and the pixel.
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d rot =
        Eigen::Vector3d(normal(rng), normal(rng), normal(rng)) * o.orientation_sigma_rad;
    const Eigen::Quaterniond qn = Eigen::Quaterniond(Eigen::AngleAxisd(rot.norm(), rot.normalized())) * q;
    const Eigen::Vector2d dpx(normal(rng), normal(rng));
    DeterministicSolver fresh(o);
    const auto f = fresh.solve(camera, s, qn, uv + dpx * o.pixel_sigma_px, 0.0);
    ASSERT_TRUE(f);
    const Eigen::Vector3d d = f->p_wrist_W - wrist;
    C += d * d.transpose() / n;
  }
  // Linear error propagation against the sampled spread, per principal axis within 20 %.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d axis = es.eigenvectors().col(i);
    const double sampled = axis.dot(C * axis), predicted = axis.dot(fix->cov_wrist_W * axis);
    EXPECT_NEAR(predicted / sampled, 1.0, 0.2) << "axis " << i;
  }
}

}  // namespace
}  // namespace armtrack::est
