// Evaluation figures: per-axis mean/std, 3D RMSE and 99th percentile, truth interpolated to states.
#include <gtest/gtest.h>
#include <armtrack/io/evaluation.hpp>

#include <nlohmann/json.hpp>

#include <cmath>

namespace armtrack::io {
namespace {

std::vector<est::TruthSample> moving_truth() {
  std::vector<est::TruthSample> truth;
  for (int k = 0; k <= 1000; ++k) {
    const double t = 0.01 * k;
    truth.push_back({t, {0, 0, 1}, {0.3, t, 1.0}, {0.5, 2.0 * t, 1.0 - t}});
  }
  return truth;
}

est::ArmEstimate state_at(double t, const Eigen::Vector3d& wrist_err, const Eigen::Vector3d& elbow_err) {
  est::ArmEstimate s;
  s.t = t;
  s.p_wrist_W = Eigen::Vector3d(0.5, 2.0 * t, 1.0 - t) + wrist_err;
  s.p_elbow_W = Eigen::Vector3d(0.3, t, 1.0) + elbow_err;
  return s;
}

TEST(Evaluation, constant_offset_gives_its_mean_and_zero_spread_at_interpolated_times) {
  std::vector<est::ArmEstimate> states;
  for (int k = 0; k < 500; ++k)
    states.push_back(state_at(0.005 + 0.013 * k, {0.01, -0.02, 0.0}, {0, 0, 0.03}));
  const auto e = evaluate(states, moving_truth());
  EXPECT_EQ(e.evaluated, 500u);
  EXPECT_NEAR(e.wrist.mean_cm[0], 1.0, 1e-9);
  EXPECT_NEAR(e.wrist.mean_cm[1], -2.0, 1e-9);
  EXPECT_NEAR(e.wrist.std_cm[1], 0.0, 1e-6);
  EXPECT_NEAR(e.wrist.rmse_cm, std::sqrt(5.0), 1e-9);
  EXPECT_NEAR(e.elbow.mean_cm[2], 3.0, 1e-9);
  EXPECT_NEAR(e.elbow.p99_cm, 3.0, 1e-9);
  EXPECT_NEAR(e.max_state_gap_s, 0.013, 1e-12);
}

TEST(Evaluation, percentile_and_rmse_see_a_single_root_flip) {
  std::vector<est::ArmEstimate> states;
  for (int k = 0; k < 1000; ++k) {
    const double err = k % 100 == 7 ? 0.30 : 0.0;  // 1 % of the rows 30 cm off
    states.push_back(state_at(0.01 * k, {err, 0, 0}, {0, 0, 0}));
  }
  const auto e = evaluate(states, moving_truth());
  EXPECT_NEAR(e.wrist.rmse_cm, std::sqrt(0.01 * 900.0), 1e-9);
  EXPECT_NEAR(e.wrist.max_cm, 30.0, 1e-9);
  EXPECT_NEAR(e.wrist.p99_cm, 0.0, 1e-9);  // exactly 1 %: the 99th percentile is still clean
  EXPECT_NEAR(e.wrist.std_cm[0], std::sqrt(0.01 * 900.0 - 0.09), 1e-9);
}

TEST(Evaluation, skips_states_outside_the_truth_and_the_first_seconds) {
  std::vector<est::ArmEstimate> states;
  for (int k = 0; k < 1200; ++k) states.push_back(state_at(-1.0 + 0.01 * k, {0.01, 0, 0}, {0, 0, 0}));
  EvalOptions o;
  o.skip_first_s = 2.0;  // states start at -1 s: evaluation starts at 1 s
  const auto e = evaluate(states, moving_truth(), o);
  EXPECT_NEAR(e.t_first, 1.0, 1e-9);
  EXPECT_NEAR(e.t_last, 10.0, 0.011);
  EXPECT_NEAR(e.wrist.mean_cm[0], 1.0, 1e-9);
  EXPECT_THROW(evaluate({state_at(20.0, {0, 0, 0}, {0, 0, 0})}, moving_truth()), std::invalid_argument);
}

TEST(Evaluation, json_and_table_carry_the_figures) {
  std::vector<est::ArmEstimate> states = {state_at(1.0, {0.01, 0, 0}, {0, 0, 0}),
                                          state_at(2.0, {0.03, 0, 0}, {0, 0, 0})};
  const auto e = evaluate(states, moving_truth());
  const auto json = nlohmann::json::parse(format_eval_json(e));
  EXPECT_DOUBLE_EQ(json["wrist"]["mean_x_cm"].get<double>(), 2.0) << json;
  EXPECT_EQ(json["modes"]["fused"], 2) << json;
  EXPECT_EQ(json["evaluated"], e.evaluated) << json;
  const std::string table = format_eval_table(e, "circle");
  EXPECT_NE(table.find("2.00/1.00"), std::string::npos) << table;
}

}  // namespace
}  // namespace armtrack::io
