#pragma once
// Gyro-aided orientation (beyond the paper): the sensor's orientation output drifts by about a degree
// in tilt and a few about the vertical over seconds (ekf.hpp), while its gyro measures the rotation
// from one sample to the next to a few hundredths of a degree. Integrating the gyro from the first
// sample gives the true orientation up to one slowly drifting rotation g; each orientation sample
// q = Exp(e) R_true is then a measurement of that rotation, z = log(q R_gyro^T) = e - g + white, and
// the sensor's error e is a zero-mean Gauss-Markov process, so over a few of its time constants the
// samples average g out. The wrist filter then works with an orientation whose error changes slowly
// instead of every few seconds.
//
// An error-state Kalman filter: nominal orientation R (gyro-integrated, corrected after each update)
// and gyro bias; error state, world frame except the bias,
//   g  (3)  R = Exp(g) R_true,                      random walk driven by the gyro's white noise;
//   db (3)  bias estimate minus true bias, sensor frame, a slow random walk;
//   e  (3)  the sensor's orientation error, q = Exp(e) R_true, first-order Gauss-Markov.
// After each update g and db are folded into the nominal (reset to zero); e stays a state.
// smooth_orientations() runs it forward and back (Rauch-Tung-Striebel) over a recorded session.
#include <armtrack/estimator/types.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace armtrack::est {

struct OrientationFilterOptions {
  bool enabled = true;              ///< false: orientation samples used as they come
  double gyro_noise_rad_s = 0.005;  ///< white gyro noise per sample, rad/s
  /// Scale-factor and axis-misalignment error of a MEMS gyro, as a fraction of the rate: in fast
  /// movement it, not the white noise, limits how well the gyro carries the orientation.
  double gyro_scale_sigma = 0.01;
  /// false: a rate sample is the rate at its time stamp (the interchange format's reading, and the
  /// simulator's), a step uses the mean of its two ends; true: it is the mean over the interval
  /// before its stamp (many MEMS parts after decimation), a step uses the later sample.
  bool rate_is_interval_mean = false;
  double gyro_bias_sigma_rad_s = 0.005;        ///< prior std of the gyro bias left after calibration, rad/s
  double gyro_bias_walk_rad_s2 = 1e-4;         ///< random walk of the gyro bias, rad/s per sqrt(s)
  double sensor_sigma_horizontal_rad = 0.014;  ///< stationary std of e about world x and y, rad
  double sensor_sigma_vertical_rad = 0.044;    ///< stationary std of e about world z (heading), rad
  double sensor_tau_s = 3.0;                   ///< correlation time of e, s
  double sensor_white_rad = 0.0052;            ///< white part of the sensor's orientation error, rad
  /// A step longer than this (a gap in the stream) restarts the filter, s.
  double max_step_s = 0.5;
  /// Correlation time of the error left in the filtered orientation, s: it changes as the filter
  /// averages the sensor's drift out, over a few of its time constants. Enabled, this replaces the
  /// wrist filter's EkfOptions::orient_tau_s (the sensor's own, 3 s).
  double residual_tau_s = 10.0;
  /// The same for the smoothed orientation (`--smooth`), s: one rotation for the whole session, nearly.
  double smoothed_residual_tau_s = 30.0;
};

using OrientationVector = Eigen::Matrix<double, 9, 1>;
using OrientationMatrix = Eigen::Matrix<double, 9, 9>;

class OrientationFilter {
 public:
  explicit OrientationFilter(OrientationFilterOptions options = {}) : options_(options) {}

  /// Feeds one sample (time strictly increasing) and returns it with the filtered orientation.
  ImuMeasurement correct(const ImuMeasurement& imu);

  /// std of the corrected orientation's error about world x, y, z (rad), from the filter's covariance.
  Eigen::Vector3d sigma_rad() const { return P_.block<3, 3>(0, 0).diagonal().cwiseSqrt(); }

  const OrientationFilterOptions& options() const { return options_; }
  /// The gyro bias estimated so far (subtracted from the rates), rad/s, sensor frame.
  const Eigen::Vector3d& gyro_bias_B() const { return bias_B_; }

  /// One step of the forward pass, kept for the smoother.
  struct Step {
    double t = 0.0;
    Eigen::Quaterniond q_W_B;  ///< nominal after the update (the filtered orientation)
    Eigen::Matrix3d F_gb;      ///< d g(k) / d db(k-1) of the prediction into this step
    OrientationVector x;       ///< error state after the update and reset
    OrientationMatrix P;       ///< its covariance
    bool restart = false;      ///< the filter started here (no prediction into this step)
    bool filtered = false;     ///< false: the sample was passed through (no gyro, disabled, not newer)
    double rate_rad_s = 0.0;   ///< |angular rate| of the prediction into this step
  };
  const Step& last_step() const { return last_; }

  /// The prediction's F (F_gb = -R_nominal dt) and Q (rate: the step's |angular rate|, rad/s) over dt.
  OrientationMatrix transition(double dt, const Eigen::Matrix3d& F_gb) const;
  OrientationMatrix process_noise(double dt, double rate_rad_s = 0.0) const;

 private:
  void start(const ImuMeasurement& imu);

  OrientationFilterOptions options_;
  bool started_ = false;
  double t_ = 0.0;
  Eigen::Quaterniond q_nom_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d bias_B_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_prev_B_ = Eigen::Vector3d::Zero();
  OrientationVector x_ = OrientationVector::Zero();
  OrientationMatrix P_ = OrientationMatrix::Zero();
  Step last_;
};

/// Causal: every sample's orientation replaced by the forward filter's.
void filter_orientations(std::vector<ImuMeasurement>& imu, const OrientationFilterOptions& options);

/// Offline: every sample's orientation replaced by the smoothed one (all samples, both directions).
void smooth_orientations(std::vector<ImuMeasurement>& imu, const OrientationFilterOptions& options);

}  // namespace armtrack::est
