#include <gtest/gtest.h>
#include <armtrack/live/convert.hpp>
#include <armtrack/live/health.hpp>
#include <armtrack/live/input_gate.hpp>
#include <armtrack/live/session.hpp>

#include <cmath>
#include <limits>
#include <set>

using namespace armtrack;

namespace {
constexpr int64_t kNow = 1'800'000'000'000'000'000;  // 2027

armtrack_msg_ImuSample imu_at(int64_t t_ns, uint32_t sensor = 1) {
  armtrack_msg_ImuSample s{};
  s.sensor_id = sensor;
  s.t_meas_ns = t_ns;
  s.q_W_B = {1, 0, 0, 0};
  s.f_B = {0, 0, 9.81};
  return s;
}
}  // namespace

TEST(SessionId, ids_are_unique_and_sort_by_start_time) {
  std::set<std::string> ids;
  std::string previous;
  for (int i = 0; i < 200; ++i) {
    const int64_t t = kNow + static_cast<int64_t>(i) * 1'000'000;  // 1 ms apart
    const std::string id = live::make_session_id(t);
    EXPECT_TRUE(live::valid_session_id(id)) << id;
    EXPECT_LT(previous, id);
    previous = id;
    ids.insert(id);
    ids.insert(live::make_session_id(t));  // same millisecond, another opener
  }
  EXPECT_GT(ids.size(), 390u);  // 4 random hex digits: a rare collision within one ms is allowed
}

TEST(SessionInfo, rejects_invalid_patient_code_and_carries_subject_and_camera) {
  live::SessionSpec spec;
  spec.patient_id = "has space";
  EXPECT_THROW(live::make_session_info(spec, "x", kNow), std::invalid_argument);
  spec.patient_id = "P_01-a";
  spec.subject.upper_arm_length = 0.31;
  spec.subject.imu_segment = est::ImuSegment::kUpperArm;
  spec.camera.K(0, 2) = 321.5;
  spec.camera.t_cw = {0.1, 0.2, 2.0};
  spec.camera.dist(4) = -0.01;
  const auto info = live::make_session_info(spec, "ID", kNow);
  EXPECT_STREQ(info.patient_id, "P_01-a");
  EXPECT_EQ(info.state, armtrack_msg_SESSION_OPEN);
  const auto subject = live::to_est(info.subject);
  EXPECT_DOUBLE_EQ(subject.upper_arm_length, 0.31);
  EXPECT_EQ(subject.imu_segment, est::ImuSegment::kUpperArm);
  const auto camera = live::to_est(info.camera);
  EXPECT_DOUBLE_EQ(camera.K(0, 2), 321.5);
  EXPECT_DOUBLE_EQ(camera.t_cw.z(), 2.0);
  EXPECT_DOUBLE_EQ(camera.dist(4), -0.01);
  const auto done = live::closed(info, kNow + 5);
  EXPECT_EQ(done.state, armtrack_msg_SESSION_CLOSED);
  EXPECT_EQ(done.t_end_ns, kNow + 5);
}

TEST(Convert, imu_time_is_seconds_from_the_time_base_with_nanosecond_resolution) {
  live::TimeBase base{kNow};
  const auto m = live::to_est(imu_at(kNow + 1'234'567'891), base);
  EXPECT_NEAR(m.t, 1.234567891, 1e-12);
  EXPECT_EQ(base.ns(m.t), kNow + 1'234'567'891);
  EXPECT_DOUBLE_EQ(m.f_B.z(), 9.81);
  EXPECT_FALSE(m.m_B.has_value());
}

TEST(Convert, occluded_detection_has_no_pixel) {
  armtrack_msg_Detection d{};
  d.t_exposure_ns = kNow;
  d.state = armtrack_msg_DETECTION_OCCLUDED;
  d.u_px = 10;
  EXPECT_FALSE(live::to_est(d, live::TimeBase{kNow}).uv_px.has_value());
  d.state = armtrack_msg_DETECTION_OK;
  EXPECT_DOUBLE_EQ(live::to_est(d, live::TimeBase{kNow}).uv_px->x(), 10.0);
}

TEST(Convert, inertial_mode_sets_inertial_only_flag) {
  est::ArmEstimate e;
  e.mode = est::Mode::kInertial;
  e.cov_wrist_W(0, 1) = 3.0;
  const auto s = live::to_msg(e);
  EXPECT_TRUE(s.flags & armtrack_msg_ARM_INERTIAL_ONLY);
  EXPECT_FALSE(s.flags & armtrack_msg_ARM_VISION_USED);
  EXPECT_DOUBLE_EQ(s.cov_wrist_W[1], 3.0);
  EXPECT_EQ(s.track, armtrack_msg_TRACK_CAUSAL);
  EXPECT_EQ(s.lag_s, 0.0);
}

TEST(Convert, lagged_ambiguous_state_carries_its_track_lag_flag_and_elbow_covariance) {
  est::ArmEstimate e;
  e.ambiguous = true;
  e.cov_elbow_W(2, 0) = 4e-4;
  const auto s = live::to_msg(e, armtrack_msg_TRACK_LAGGED, 0.5);
  EXPECT_EQ(s.track, armtrack_msg_TRACK_LAGGED);
  EXPECT_EQ(s.lag_s, 0.5);
  EXPECT_TRUE(s.flags & armtrack_msg_ARM_AMBIGUOUS);
  EXPECT_DOUBLE_EQ(s.cov_elbow_W[6], 4e-4);
  EXPECT_STREQ(live::mode_text(s), "uncertain");
  const auto back = live::to_est(s, live::TimeBase{});
  EXPECT_TRUE(back.ambiguous);
  EXPECT_DOUBLE_EQ(back.cov_elbow_W(2, 0), 4e-4);
}

TEST(InputGate, rejects_nan_old_future_backwards_and_wrong_sensor_and_counts_each) {
  live::InputGate gate;
  EXPECT_EQ(gate.check(imu_at(kNow - 10'000'000), kNow, 1), live::Reject::kNone);
  auto nan = imu_at(kNow - 9'000'000);
  nan.f_B.y = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(gate.check(nan, kNow, 1), live::Reject::kNotFinite);
  EXPECT_EQ(gate.check(imu_at(kNow - 5'000'000'000), kNow, 1), live::Reject::kTooOld);
  EXPECT_EQ(gate.check(imu_at(kNow + 5'000'000'000), kNow, 1), live::Reject::kFromFuture);
  EXPECT_EQ(gate.check(imu_at(kNow - 20'000'000), kNow, 1), live::Reject::kOutOfOrder);
  EXPECT_EQ(gate.check(imu_at(kNow - 8'000'000, 7), kNow, 1), live::Reject::kWrongSensor);
  // The good stream carries on after the bad samples.
  EXPECT_EQ(gate.check(imu_at(kNow - 8'000'000), kNow, 1), live::Reject::kNone);
  EXPECT_EQ(gate.counts().total(), 5u);
  EXPECT_NE(gate.counts().summary().find("out of order 1"), std::string::npos);
}

// Finite but beyond any sensor: a gyro at 1e308 rad/s overflowed the integration into a NaN arm
// (found by the dds_samples fuzz target); such samples are refused like NaN, and said.
TEST(InputGate, refuses_finite_values_beyond_any_sensor) {
  live::InputGate gate;
  auto spin = imu_at(kNow - 10'000'000);
  spin.omega_B.z = -1e308;
  EXPECT_EQ(gate.check(spin, kNow, 1), live::Reject::kOutOfRange);
  auto force = imu_at(kNow - 9'000'000);
  force.f_B.x = 5000;
  EXPECT_EQ(gate.check(force, kNow, 1), live::Reject::kOutOfRange);
  auto fast = imu_at(kNow - 8'000'000);
  fast.omega_B.x = 30;  // 1700 deg/s: fast, but real
  fast.f_B.z = 150;
  EXPECT_EQ(gate.check(fast, kNow, 1), live::Reject::kNone);
  armtrack_msg_Detection d{};
  d.t_exposure_ns = kNow - 7'000'000;
  d.state = armtrack_msg_DETECTION_OK;
  d.u_px = 3e9;
  d.v_px = 240;
  EXPECT_EQ(gate.check(d, kNow), live::Reject::kOutOfRange);
  EXPECT_NE(gate.counts().summary().find("out of range 3"), std::string::npos) << gate.counts().summary();
}

TEST(Session, a_calibration_or_subject_that_overflows_is_refused_in_plain_words) {
  live::SessionSpec spec;
  spec.patient_id = "P01";
  spec.camera.K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
  spec.camera.t_cw = Eigen::Vector3d(0, -1.4, 2.0);
  auto ok = live::make_session_info(spec, "S1", kNow);
  EXPECT_EQ(live::session_problem(ok), "");
  auto focal = ok;
  focal.camera.camera_matrix[0] = 1e308;
  EXPECT_NE(live::session_problem(focal).find("focal length"), std::string::npos);
  auto tiny = ok;
  tiny.camera.camera_matrix[4] = 4.9e-324;
  EXPECT_NE(live::session_problem(tiny).find("focal length"), std::string::npos);
  auto far = ok;
  far.subject.p_shoulder_W.x = 1e300;
  EXPECT_NE(live::session_problem(far).find("within 100 m"), std::string::npos);
  auto cam = ok;
  cam.camera.t_cw[2] = -1e200;
  EXPECT_NE(live::session_problem(cam).find("t_cw"), std::string::npos);
}

TEST(Health, latency_percentiles_and_rate_over_the_report_period) {
  live::StreamStats st;
  st.expected_rate_hz = 100;
  st.rate.reset(kNow);
  for (int i = 1; i <= 100; ++i) {
    st.latency_us.add(i);
    st.rate.tick();
    ++st.samples;
  }
  EXPECT_DOUBLE_EQ(st.latency_us.percentile(0.5), 50.0);
  EXPECT_DOUBLE_EQ(st.latency_us.percentile(0.99), 99.0);
  const auto h = live::make_health("fusion", "armtrack/imu", "P1", true, st, kNow + 2'000'000'000, 0, "ok");
  EXPECT_DOUBLE_EQ(h.rate_hz, 50.0);
  EXPECT_DOUBLE_EQ(h.latency_max_us, 100.0);
  EXPECT_EQ(h.samples, 100u);
  EXPECT_STREQ(h.status, "ok");
  EXPECT_EQ(st.latency_us.count(), 0u);  // the window restarts after each report
}

TEST(Health, latency_ring_keeps_only_the_most_recent_values) {
  live::LatencyStats l(10);
  for (int i = 0; i < 10; ++i) l.add(1000);
  for (int i = 0; i < 10; ++i) l.add(1);
  EXPECT_DOUBLE_EQ(l.percentile(1.0), 1.0);
  EXPECT_DOUBLE_EQ(l.max(), 1000.0);
}
