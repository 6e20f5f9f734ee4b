// The tracker on simulated sessions: every method recovers noise-free sessions, occlusions are
// bridged and flagged, wild detections are gated out, and late detections give in-order results.
#include <armtrack/estimator/batch.hpp>
#include <armtrack/estimator/tracker.hpp>
#include <armtrack/io/simulator.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace armtrack::est {
namespace {

struct Errors {
  double wrist_max = 0.0, elbow_max = 0.0;
  long rows = 0;
};

Errors errors_after(const std::vector<ArmEstimate>& estimates, const std::vector<TruthSample>& truth,
                    double t0, double t1 = 1e9) {
  Errors e;
  std::size_t j = 0;
  for (const auto& s : estimates) {
    while (j + 1 < truth.size() && truth[j + 1].t <= s.t + 1e-9) ++j;
    if (s.t < t0 || s.t > t1 || std::abs(truth[j].t - s.t) > 1e-6) continue;
    e.wrist_max = std::max(e.wrist_max, (s.p_wrist_W - truth[j].p_wrist_W).norm());
    e.elbow_max = std::max(e.elbow_max, (s.p_elbow_W - truth[j].p_elbow_W).norm());
    ++e.rows;
  }
  return e;
}

double wrist_rmse_after(const std::vector<ArmEstimate>& estimates, const std::vector<TruthSample>& truth,
                        double t0) {
  double sum2 = 0.0;
  long n = 0;
  std::size_t j = 0;
  for (const auto& s : estimates) {
    while (j + 1 < truth.size() && truth[j + 1].t <= s.t + 1e-9) ++j;
    if (s.t < t0 || std::abs(truth[j].t - s.t) > 1e-6) continue;
    sum2 += (s.p_wrist_W - truth[j].p_wrist_W).squaredNorm();
    ++n;
  }
  return n > 0 ? std::sqrt(sum2 / static_cast<double>(n)) : 1e9;
}

io::SimResult noise_free(io::SimPattern pattern, ImuSegment segment = ImuSegment::kForearm) {
  io::SimOptions o;
  o.pattern = pattern;
  o.duration_s = 12.0;
  o.imu_segment = segment;
  return io::simulate(o.noise_free());
}

// mirror: the near-tangent second-root search (on by default). It is a bet under noise; where the
// motion cannot tell the roots apart (exact data) it may keep the mirror for a while, so the tests of
// the filter machinery on other patterns than the circle switch it off (the benchmark keeps it on).
BatchResult fuse(const io::SimResult& sim, Method method, bool smooth = false, bool mirror = true) {
  TrackerOptions options;
  options.method = method;
  if (!mirror) options.mirror_spawn_m = 0.0;
  const auto& s = sim.session;
  return fuse_session(s.imu, s.detections, s.camera, s.subject, options, smooth);
}

TEST(Tracker, recovers_noise_free_sessions_to_millimetres_with_every_method) {
  const auto sim = noise_free(io::SimPattern::kCircle);
  const Errors lm = errors_after(fuse(sim, Method::kEkfLm).estimates, sim.session.truth, 1.0);
  EXPECT_GT(lm.rows, 1000);
  EXPECT_LT(lm.wrist_max, 0.005);
  EXPECT_LT(lm.elbow_max, 0.005);
  // The paper's EKF has no length constraint: depth rests on the IMU alone, centimetres at worst.
  const Errors ekf = errors_after(fuse(sim, Method::kEkf).estimates, sim.session.truth, 1.0);
  EXPECT_LT(ekf.wrist_max, 0.02);
  // Dead reckoning from the first fix: exact inputs keep it within a centimetre for seconds.
  const Errors inertial = errors_after(fuse(sim, Method::kInertial).estimates, sim.session.truth, 1.0, 4.0);
  EXPECT_LT(inertial.wrist_max, 0.01);
  const Errors smoothed = errors_after(fuse(sim, Method::kEkfLm, true).estimates, sim.session.truth, 1.0);
  EXPECT_LT(smoothed.wrist_max, 0.005);
  const auto flexion = noise_free(io::SimPattern::kFlexion, ImuSegment::kUpperArm);
  const Errors det =
      errors_after(fuse(flexion, Method::kDeterministic).estimates, flexion.session.truth, 1.0);
  EXPECT_GT(det.rows, 1000);
  EXPECT_LT(det.elbow_max, 1e-3);
  EXPECT_LT(det.wrist_max, 0.005);
}

// Issue #16 item 4: the deterministic method's wrist has one degree of freedom about the elbow (the
// hinge), filtered across frames: a noisy frame near the tangent or a wrong root no longer throws the
// wrist, nor its extrapolation between frames. Seed 9 had p99 13.5 cm with each frame's root as it was.
TEST(Tracker, deterministic_wrist_follows_the_hinge_across_frames) {
  io::SimOptions o;
  o.pattern = io::SimPattern::kFlexion;
  o.imu_segment = ImuSegment::kUpperArm;
  o.duration_s = 30.0;
  o.seed = 9;
  const auto sim = io::simulate(o);
  const auto filtered = fuse(sim, Method::kDeterministic).estimates;
  TrackerOptions raw_options;
  raw_options.method = Method::kDeterministic;
  raw_options.deterministic.flexion_accel_density = 0.0;
  const auto& s = sim.session;
  const auto raw = fuse_session(s.imu, s.detections, s.camera, s.subject, raw_options, false).estimates;
  const auto p99 = [&](const std::vector<ArmEstimate>& estimates) {
    std::vector<double> err;
    std::size_t j = 0;
    for (const auto& e : estimates) {
      while (j + 1 < s.truth.size() && s.truth[j + 1].t <= e.t + 1e-9) ++j;
      if (e.t >= 1.0) err.push_back((e.p_wrist_W - s.truth[j].p_wrist_W).norm());
    }
    std::sort(err.begin(), err.end());
    return err.empty() ? 1e9 : err[err.size() * 99 / 100];
  };
  const double rmse_f = wrist_rmse_after(filtered, s.truth, 1.0),
               rmse_r = wrist_rmse_after(raw, s.truth, 1.0);
  std::printf(
      "deterministic flexion seed 9: wrist rmse %.2f cm p99 %.2f cm (each frame's root: %.2f, %.2f)\n",
      rmse_f * 100, p99(filtered) * 100, rmse_r * 100, p99(raw) * 100);
  EXPECT_LT(rmse_f, 0.04);
  EXPECT_LT(p99(filtered), 0.08);
  EXPECT_LT(p99(filtered), p99(raw));
}

TEST(Tracker, bridges_occlusion_gaps_and_flags_them) {
  io::SimOptions o;
  o.pattern = io::SimPattern::kReach;
  o.duration_s = 30.0;
  o.occlusions = true;
  const auto sim = io::simulate(o.noise_free());
  ASSERT_FALSE(sim.occlusion_gaps.empty());
  const auto result = fuse(sim, Method::kEkfLm, false, false);
  long occluded = 0, inertial = 0;
  for (const auto& e : result.estimates) {
    for (const auto& [b, end] : sim.occlusion_gaps) {
      if (e.t > b + 0.05 && e.t < end - 0.01) {
        occluded += e.mode == Mode::kOccluded;
        inertial += e.mode == Mode::kInertial;
        EXPECT_FALSE(e.vision_used);
      }
    }
  }
  EXPECT_GT(occluded, 0);  // synthetic pixels first (eq. 20-22)
  EXPECT_GT(inertial, 0);  // then inertial with growing covariance
  const Errors e = errors_after(result.estimates, sim.session.truth, 1.0);
  EXPECT_EQ(e.rows, static_cast<long>(std::count_if(sim.session.imu.begin(), sim.session.imu.end(),
                                                    [](const ImuMeasurement& m) { return m.t >= 1.0; })));
  EXPECT_LT(e.wrist_max, 0.05);
}

TEST(Tracker, rejects_wild_detections_outside_the_gate) {
  io::SimOptions o;
  o.pattern = io::SimPattern::kCircle;
  o.duration_s = 20.0;
  auto clean = o.noise_free();
  clean.outlier_fraction = 0.03;
  const auto sim = io::simulate(clean);
  ASSERT_GT(sim.outlier_rows.size(), 5u);
  const auto result = fuse(sim, Method::kEkfLm);
  EXPECT_GE(result.stats.rejected, static_cast<long>(sim.outlier_rows.size() * 8 / 10));
  EXPECT_LE(result.stats.rejected, static_cast<long>(sim.outlier_rows.size()) + 2);
  EXPECT_LT(errors_after(result.estimates, sim.session.truth, 1.0).wrist_max, 0.01);
}

TEST(Tracker, map_smoother_beats_the_causal_filter_and_finds_the_time_offset) {
  io::SimOptions o;
  o.pattern = io::SimPattern::kReach;
  o.duration_s = 20.0;
  o.time_offset_s = 0.04;  // detection stamps 40 ms late
  const auto sim = io::simulate(o);
  const BatchResult causal = fuse(sim, Method::kEkfLm);
  const BatchResult smoothed = fuse(sim, Method::kEkfLm, true);
  ASSERT_EQ(smoothed.estimates.size(), causal.estimates.size());
  const double rmse_causal = wrist_rmse_after(causal.estimates, sim.session.truth, 1.0);
  const double rmse_smoothed = wrist_rmse_after(smoothed.estimates, sim.session.truth, 1.0);
  EXPECT_LT(rmse_smoothed, 0.6 * rmse_causal);
  EXPECT_LT(rmse_smoothed, 0.02);
  // Detections were seen at stamp + offset: -40 ms.
  EXPECT_NEAR(smoothed.time_offset_s, -0.04, 0.01);
}

TEST(Tracker, estimates_the_camera_time_offset_from_pixels_and_inertia_only) {
  io::SimOptions o;
  o.pattern = io::SimPattern::kRectangle;
  o.duration_s = 20.0;
  const auto plain = io::simulate(o);
  o.time_offset_s = 0.04;  // detection stamps 40 ms late: seen at stamp - 40 ms
  const auto late = io::simulate(o);
  const BatchResult a = fuse(plain, Method::kEkfLm);
  const BatchResult b = fuse(late, Method::kEkfLm);
  EXPECT_NEAR(a.time_offset_s, 0.0, 0.008);
  EXPECT_NEAR(b.time_offset_s, -0.04, 0.008);
  // Estimated in the constrained filter itself, the offset absorbs the near-tangent length residuals.
  TrackerOptions joint;
  joint.separate_time_offset = false;
  const auto& s = late.session;
  const BatchResult c = fuse_session(s.imu, s.detections, s.camera, s.subject, joint, false);
  EXPECT_GT(std::abs(c.time_offset_s + 0.04), std::abs(b.time_offset_s + 0.04));
}

TEST(Tracker, root_repair_flips_a_segment_left_on_the_mirror_root) {
  io::SimOptions o;
  o.pattern = io::SimPattern::kCircle;
  o.duration_s = 12.0;
  const auto sim = io::simulate(o);
  const auto& s = sim.session;
  // The true track from 1 s on, with the samples 5.5-6.5 s (|cos(ray, upper arm)| about 0.55, roots
  // about 30 cm apart) reflected to the other root of the length constraint.
  const std::size_t first = 100;
  std::vector<ArmEstimate> estimates;
  for (std::size_t i = first; i < s.imu.size(); ++i) {
    ArmEstimate e;
    e.t = s.imu[i].t;
    e.p_wrist_W = s.truth[i].p_wrist_W;
    e.v_wrist_W = (s.truth[i + 1 < s.truth.size() ? i + 1 : i].p_wrist_W - s.truth[i - 1].p_wrist_W) / 0.02;
    estimates.push_back(e);
  }
  const Eigen::Vector3d c_W = camera_center_W(s.camera);
  double moved = 0.0;
  for (std::size_t i = 550; i < 650; ++i) {
    ArmEstimate& e = estimates[i - first];
    const Eigen::Vector3d d = (e.p_wrist_W - c_W).normalized();
    const Eigen::Vector3d elbow =
        e.p_wrist_W + s.imu[i].q_W_B * Eigen::Vector3d(-s.subject.forearm_length, 0, 0);
    const double c = (elbow - s.subject.p_shoulder_W).dot(d);
    e.p_wrist_W -= 2.0 * c * d;
    e.v_wrist_W -= 2.0 * e.v_wrist_W.dot(d) * d;
    moved = std::max(moved, std::abs(2.0 * c));
  }
  ASSERT_GT(moved, 0.15);
  const EkfOptions ekf;
  const MapSmootherOptions mo;
  EXPECT_GE(repair_mirror_segments(s.imu, first, s.detections, s.camera, s.subject, ekf, mo, 0.0, estimates),
            1);
  for (std::size_t i = 560; i < 640; i += 10)
    EXPECT_LT((estimates[i - first].p_wrist_W - s.truth[i].p_wrist_W).norm(), 0.05) << s.imu[i].t;
}

TEST(Tracker, late_detections_give_the_in_order_result) {
  io::SimOptions o;
  o.pattern = io::SimPattern::kRectangle;
  o.duration_s = 8.0;
  const auto sim = io::simulate(o);
  const auto& s = sim.session;
  TrackerOptions options;
  options.history_s = 100.0;  // keep every estimate for the comparison
  Tracker in_order(s.camera, s.subject, options), late(s.camera, s.subject, options);
  // In order: by time. Late: each detection delivered after the 4th IMU sample past its time.
  std::size_t d_in = 0, d_late = 0;
  for (std::size_t i = 0; i < s.imu.size(); ++i) {
    in_order.feed_imu(s.imu[i]);
    late.feed_imu(s.imu[i]);
    const double t_next = i + 1 < s.imu.size() ? s.imu[i + 1].t : 1e9;
    while (d_in < s.detections.size() && s.detections[d_in].t < t_next)
      in_order.feed_detection(s.detections[d_in++]);
    while (d_late < s.detections.size() && s.detections[d_late].t + 0.04 < s.imu[i].t)
      EXPECT_TRUE(late.feed_detection(s.detections[d_late++]));
  }
  while (d_late < s.detections.size()) late.feed_detection(s.detections[d_late++]);
  EXPECT_GT(late.stats().late, 100);
  const auto& a = in_order.recent_estimates();
  const auto& b = late.recent_estimates();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_DOUBLE_EQ(a[k].t, b[k].t);
    EXPECT_LT((a[k].p_wrist_W - b[k].p_wrist_W).norm(), 1e-9) << a[k].t;
  }
}

TEST(Tracker, drops_detections_older_than_the_history) {
  const auto sim = noise_free(io::SimPattern::kCircle);
  const auto& s = sim.session;
  TrackerOptions options;
  options.history_s = 0.5;
  Tracker tracker(s.camera, s.subject, options);
  for (std::size_t i = 0; i < 300; ++i) tracker.feed_imu(s.imu[i]);
  EXPECT_FALSE(tracker.feed_detection(s.detections[2]));
  EXPECT_EQ(tracker.stats().too_late, 1);
}

}  // namespace
}  // namespace armtrack::est
