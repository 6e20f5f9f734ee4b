// Gyro-aided orientation on simulated IMU streams: the filtered orientation is closer to the truth
// than the sensor's, the smoothed one closer still; a gyro bias is learnt; exact data comes through
// unchanged; a stream without gyro is passed through; a jump of the sensor's output restarts it.
#include <armtrack/estimator/orientation_filter.hpp>
#include <armtrack/io/simulator.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace armtrack::est {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Stream {
  io::SimOptions options;
  std::vector<ImuMeasurement> imu;
  std::vector<Eigen::Quaterniond> truth;
};

Stream simulated(double duration_s, bool exact, int seed = 1) {
  Stream s;
  s.options.pattern = io::SimPattern::kCircle;
  s.options.duration_s = duration_s;
  s.options.seed = seed;
  if (exact) s.options = s.options.noise_free();
  s.imu = io::simulate(s.options).session.imu;
  for (const auto& m : s.imu)
    s.truth.emplace_back(io::sim_sensor_pose(s.options, io::sim_arm_pose(s.options, m.t)).second);
  return s;
}

// The error rotation of each sample from t0 on (world frame, deg): q = Exp(err) q_true.
std::vector<Eigen::Vector3d> errors_deg(const std::vector<ImuMeasurement>& imu,
                                        const std::vector<Eigen::Quaterniond>& truth, double t0) {
  std::vector<Eigen::Vector3d> e;
  for (std::size_t k = 0; k < imu.size(); ++k) {
    if (imu[k].t < t0) continue;
    const Eigen::AngleAxisd aa(imu[k].q_W_B * truth[k].conjugate());
    e.push_back(aa.axis() * std::remainder(aa.angle(), 2.0 * 3.14159265358979323846) / kDeg);
  }
  return e;
}

// RMS angle (deg) between the samples' orientation and the truth, from t0 on.
double rms_error_deg(const std::vector<ImuMeasurement>& imu, const std::vector<Eigen::Quaterniond>& truth,
                     double t0) {
  double sum2 = 0.0;
  const auto e = errors_deg(imu, truth, t0);
  for (const auto& v : e) sum2 += v.squaredNorm();
  return std::sqrt(sum2 / static_cast<double>(e.size()));
}

// The same about the mean error rotation: what changes within the session (a constant rotation of
// the whole track is the part no amount of averaging over one session removes).
double rms_varying_deg(const std::vector<ImuMeasurement>& imu, const std::vector<Eigen::Quaterniond>& truth,
                       double t0) {
  const auto e = errors_deg(imu, truth, t0);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : e) mean += v / static_cast<double>(e.size());
  double sum2 = 0.0;
  for (const auto& v : e) sum2 += (v - mean).squaredNorm();
  return std::sqrt(sum2 / static_cast<double>(e.size()));
}

TEST(OrientationFilter, FilteredAndSmoothedBeatTheSensorAtTheIssuesNoise) {
  const Stream s = simulated(60.0, false);
  auto filtered = s.imu, smoothed = s.imu;
  filter_orientations(filtered, {});
  smooth_orientations(smoothed, {});
  const double raw = rms_error_deg(s.imu, s.truth, 10.0);
  const double causal = rms_error_deg(filtered, s.truth, 10.0);
  const double offline = rms_error_deg(smoothed, s.truth, 10.0);
  const double raw_v = rms_varying_deg(s.imu, s.truth, 10.0);
  const double causal_v = rms_varying_deg(filtered, s.truth, 10.0);
  const double offline_v = rms_varying_deg(smoothed, s.truth, 10.0);
  std::printf(
      "orientation error RMS after 10 s (about its mean): sensor %.2f (%.2f), filtered %.2f (%.2f), "
      "smoothed %.2f (%.2f) deg\n",
      raw, raw_v, causal, causal_v, offline, offline_v);
  EXPECT_GT(raw, 1.5);  // the issue's 0.8 / 0.8 / 2.5 deg drift plus 0.3 deg white
  EXPECT_LT(causal, 0.6 * raw);
  EXPECT_LT(offline, causal);
  EXPECT_LT(causal_v, 0.5 * raw_v);
  EXPECT_LT(offline_v, 0.5 * causal_v);
}

TEST(OrientationFilter, LearnsAGyroBias) {
  Stream s = simulated(60.0, false, 2);
  const Eigen::Vector3d bias_B(0.3 * kDeg, -0.2 * kDeg, 0.25 * kDeg);  // rad/s, a real MEMS gyro's size
  for (auto& m : s.imu) m.omega_B += bias_B;
  OrientationFilter filter;
  auto filtered = s.imu;
  for (auto& m : filtered) m = filter.correct(m);
  EXPECT_LT((filter.gyro_bias_B() - bias_B).norm(), 0.1 * kDeg) << filter.gyro_bias_B().transpose() / kDeg;
  EXPECT_LT(rms_error_deg(filtered, s.truth, 20.0), 0.7 * rms_error_deg(s.imu, s.truth, 20.0));
}

TEST(OrientationFilter, ExactDataComesThroughUnchanged) {
  const Stream s = simulated(20.0, true);
  auto filtered = s.imu, smoothed = s.imu;
  filter_orientations(filtered, {});
  smooth_orientations(smoothed, {});
  EXPECT_LT(rms_error_deg(filtered, s.truth, 0.0), 0.01);
  EXPECT_LT(rms_error_deg(smoothed, s.truth, 0.0), 0.01);
}

TEST(OrientationFilter, PassesThroughWithoutGyroAndRestartsOnAJump) {
  Stream s = simulated(10.0, false);
  auto no_gyro = s.imu;
  for (auto& m : no_gyro) m.omega_B.setZero();
  auto out = no_gyro;
  filter_orientations(out, {});
  for (std::size_t k = 0; k < out.size(); ++k) ASSERT_TRUE(out[k].q_W_B.isApprox(no_gyro[k].q_W_B, 0.0));
  // The sensor's output turns by 40 deg about the vertical at 5 s (a heading reset): from there on the
  // filter follows the new output, not the gyro's integration of the old one.
  auto jumped = s.imu;
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(40.0 * kDeg, Eigen::Vector3d::UnitZ()));
  std::vector<Eigen::Quaterniond> truth = s.truth;
  for (std::size_t k = 0; k < jumped.size(); ++k) {
    if (jumped[k].t < 5.0) continue;
    jumped[k].q_W_B = turn * jumped[k].q_W_B;
    truth[k] = turn * truth[k];
  }
  OrientationFilter filter;
  for (auto& m : jumped) m = filter.correct(m);
  for (std::size_t k = 0; k < jumped.size(); ++k) {
    if (jumped[k].t >= 5.0) {
      ASSERT_LT(jumped[k].q_W_B.angularDistance(truth[k]), 10.0 * kDeg) << jumped[k].t;
    }
  }
}

}  // namespace
}  // namespace armtrack::est
