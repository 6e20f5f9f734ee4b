#pragma once
// The probabilistic method's filter, paper section 6.2 (eq. 17-23), extended: the state is the wrist
// position (eq. 17), its velocity, a world-frame accelerometer bias and the camera-IMU time offset.
//
// Orientation error states: the sensor's orientation drifts (Gauss-Markov, seconds) by about a degree
// in tilt and a few about the vertical. That error leaks gravity into the acceleration,
// a_true = a_meas + f_W x eps (0.8 deg of tilt: 0.14 m/s^2), and moves the elbow of eq. (16),
// elbow = p - u_W + eps x u_W with u_W = R_meas (L2, 0, 0) (2.5 deg of heading: 1.1 cm), which the
// upper-arm length constraint then turns into depth error, tens of centimetres where the camera ray
// grazes the upper-arm sphere. Estimating eps (observable through the constraint and the pixels'
// agreement with the integrated acceleration) removes both. The bias state keeps what is left: the
// sensor's own accelerometer bias (a few 0.01 m/s^2), in the world frame so the prediction stays linear.
// The tracker first filters the orientation with the gyro (orientation_filter.hpp); eps is then the
// error that filter leaves, the same model with a longer correlation time (its residual_tau_s).
// Time offset td: a detection stamped t saw the wrist at t + td on the IMU clock, so the measurement
// model is proj(p + v td) at the state time t (first order in td).
#include <armtrack/estimator/camera.hpp>
#include <armtrack/estimator/types.hpp>

#include <Eigen/Core>

namespace armtrack::est {

inline constexpr int kStateDim = 13;
inline constexpr int kIdxP = 0;    ///< wrist position, m, world
inline constexpr int kIdxV = 3;    ///< wrist velocity, m/s, world
inline constexpr int kIdxB = 6;    ///< acceleration bias (added to the measured a_W), m/s^2, world
inline constexpr int kIdxE = 9;    ///< sensor orientation error eps (R_meas = Exp(eps) R_true), rad, world
inline constexpr int kIdxTd = 12;  ///< camera-IMU time offset, s
using StateVector = Eigen::Matrix<double, kStateDim, 1>;
using StateMatrix = Eigen::Matrix<double, kStateDim, kStateDim>;

struct EkfOptions {
  double accel_noise_mps2 = 0.4;           ///< white accelerometer noise per sample, m/s^2 (paper: 0.4)
  double imu_rate_hz = 100.0;              ///< nominal IMU rate, converts the per-sample noise to a density
  double bias_sigma_mps2 = 0.05;           ///< stationary std of the world-frame bias process, m/s^2
  double bias_tau_s = 30.0;                ///< correlation time of the bias process, s
  bool estimate_orientation_error = true;  ///< false: eps held at 0 (the sensor's orientation trusted)
  double orient_sigma_horizontal_rad = 0.015;  ///< stationary std of eps about world x and y, rad
  double orient_sigma_vertical_rad = 0.044;    ///< stationary std of eps about world z (heading), rad
  double orient_tau_s = 3.0;                   ///< correlation time of eps, s
  double pixel_sigma_px = 4.0;                 ///< detection noise, px (paper: 4)
  double gate_chi2 = 13.8;                     ///< eq. (23) gate on the 2-dof NIS (13.8 = 99.9 %)
  bool estimate_bias = true;                   ///< false: bias fixed at 0 (paper's EKF)
  bool estimate_time_offset = true;            ///< false: td fixed at its initial value
  double time_offset_sigma0_s = 0.05;          ///< prior std of td, s
  /// td is held at its initial value for this long after initialize(), s: while the velocity is still
  /// unknown, proj(p + v td) is bilinear in v and td and a first fix can pull td anywhere.
  double time_offset_delay_s = 0.0;
  double time_offset_walk_s_per_sqrt_s = 1e-5;  ///< random walk of td
  double init_position_sigma_m = 0.05;          ///< initial wrist position std, m (per axis)
  double init_velocity_sigma_mps = 0.5;         ///< initial velocity std, m/s
};

/// Gaussian state at one time.
struct EkfState {
  double t = 0.0;
  StateVector x = StateVector::Zero();
  StateMatrix P = StateMatrix::Identity();
};

/// Result of a pixel innovation test, eq. (23).
struct PixelInnovation {
  bool valid = false;  ///< the predicted point is in front of the camera
  Eigen::Vector2d residual_px = Eigen::Vector2d::Zero();
  Eigen::Matrix2d S = Eigen::Matrix2d::Identity();  ///< innovation covariance, px^2
  double nis = 0.0;                                 ///< r^T S^-1 r
  Eigen::Matrix<double, 2, kStateDim> H = Eigen::Matrix<double, 2, kStateDim>::Zero();
};

/// The filter. predict() at every IMU sample (and at detection times in between); updates at
/// detection times. All functions are cheap (fixed-size Eigen) and allocation-free.
class WristEkf {
 public:
  explicit WristEkf(EkfOptions options = {}) : options_(options) {}

  /// Starts the filter at time t with a wrist position, velocity and position std (m).
  void initialize(double t, const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W, double td_s = 0.0);

  /// eq. (18) with eq. (4-6): constant measured world acceleration a_W over [t, t_to].
  void predict(const Eigen::Vector3d& a_W, double t_to);

  /// F of a prediction over dt with specific force f_W (m/s^2, world) (for the smoother); Q likewise.
  StateMatrix transition(double dt, const Eigen::Vector3d& f_W) const;
  StateMatrix process_noise(double dt) const;

  /// Predicted measurement and its innovation statistics for a raw pixel, eq. (19, 23).
  PixelInnovation innovation(const CameraModel& camera, const Eigen::Vector2d& uv_px, double sigma_px) const;

  /// eq. (19): Kalman correction with an innovation computed by innovation(). Joseph form.
  void correct(const PixelInnovation& innovation, double sigma_px);

  /// Scalar correction |p - R L2 x - s| = L1 (upper-arm length, eq. 24) with std sigma_m.
  void correct_upper_arm_length(const Subject& subject, const Eigen::Quaterniond& q_W_B, double sigma_m);

  /// Replaces the state with a refined one (LM result fed back).
  void set_state(const StateVector& x, const StateMatrix& P) {
    state_.x = x;
    state_.P = P;
  }

  /// Sets the time offset (a value estimated elsewhere, see TrackerOptions::separate_time_offset).
  void set_time_offset(double td_s) { state_.x(kIdxTd) = td_s; }

  const EkfState& state() const { return state_; }
  const EkfOptions& options() const { return options_; }
  Eigen::Vector3d p_W() const { return state_.x.segment<3>(kIdxP); }
  Eigen::Vector3d v_W() const { return state_.x.segment<3>(kIdxV); }
  double time_offset_s() const { return state_.x(kIdxTd); }

 private:
  Eigen::Vector3d orientation_variance() const;  ///< stationary variances of eps, rad^2

  EkfOptions options_;
  EkfState state_;
  double t_init_ = 0.0;
  bool td_active_ = false;  ///< td is being estimated (its variance was released)
};

/// Residual and Jacobian of the measurement model proj(p + v td) (2 x kStateDim); false when the point
/// is behind the camera.
bool pixel_model(const CameraModel& camera, const StateVector& x, Eigen::Vector2d* uv_px,
                 Eigen::Matrix<double, 2, kStateDim>* H);

/// Elbow of eq. (16) corrected by the orientation error state: p - u_W + eps x u_W.
Eigen::Vector3d elbow_estimate(const Subject& subject, const Eigen::Quaterniond& q_W_B, const StateVector& x);

/// Covariance of elbow_estimate(), m^2: J P J^T with J = d elbow / d(p, eps) = [I, -[u_W]x]. When eps
/// is not estimated (its variance 0) its stationary model in `options` stands in for it: the
/// sensor's orientation error moves the elbow whether the filter estimates it or not.
Eigen::Matrix3d elbow_covariance(const Subject& subject, const Eigen::Quaterniond& q_W_B,
                                 const StateMatrix& P, const EkfOptions& options);

/// [w]x: the matrix of the cross product, skew(w) v = w x v.
Eigen::Matrix3d skew(const Eigen::Vector3d& w);

/// Upper-arm length residual |p - R L2 x - s| - L1 (m) and its Jacobian w.r.t. the state (eq. 24, in
/// distance form: better conditioned than the paper's squared form, same root).
double upper_arm_residual(const Subject& subject, const Eigen::Quaterniond& q_W_B, const StateVector& x,
                          Eigen::Matrix<double, 1, kStateDim>* H);

}  // namespace armtrack::est
