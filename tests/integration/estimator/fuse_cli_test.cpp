// armtrack fuse as a user runs it on a simulated session folder: states.csv where the issue says,
// the smoother better than the causal track, the gyro-aided orientation better than the sensor's as
// measured, and a wrong flag or a missing folder said plainly.
#include <armtrack/io/evaluation.hpp>
#include <armtrack/io/session_folder.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "common/process.hpp"
#include "test_dir.hpp"

using armtrack::testing::run_command;
namespace fs = std::filesystem;

namespace {

std::string armtrack_bin() { return armtrack::testing::bin_dir() + "/armtrack"; }

// Wrist RMSE (cm) of a states.csv against the session's truth.csv, after the first second
// (what `armtrack eval` prints).
double wrist_rmse_cm(const fs::path& states, const fs::path& truth_csv) {
  const auto e = armtrack::io::evaluate(armtrack::io::read_states_csv(states),
                                        armtrack::io::read_truth_csv(truth_csv), {.skip_first_s = 1.0});
  EXPECT_GT(e.evaluated, 2000u);
  return e.wrist.rmse_cm;
}

}  // namespace

TEST(FuseCli, fuses_a_session_folder_the_smoother_and_the_gyro_aided_orientation_do_better) {
  armtrack::io::testing::TempDir dir;
  const fs::path s = dir.path() / "s";
  int rc = -1;
  const auto sim = run_command(armtrack_bin() + " sim --pattern circle --duration 30 -o " + s.string(), &rc);
  ASSERT_EQ(rc, 0) << sim;

  const auto causal = run_command(armtrack_bin() + " fuse " + s.string(), &rc);
  ASSERT_EQ(rc, 0) << causal;
  EXPECT_NE(causal.find("ekf-lm"), std::string::npos) << causal;  // the default for a forearm IMU
  std::ifstream in(s / "states.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("t,wx,wy,wz,ex,ey,ez,flexion_deg,elevation_deg,plane_deg,rotation_deg,mode", 0), 0u)
      << header;

  const auto smooth = run_command(
      armtrack_bin() + " fuse " + s.string() + " --smooth -o " + (dir.path() / "smooth.csv").string(), &rc);
  ASSERT_EQ(rc, 0) << smooth;
  const auto raw =
      run_command(armtrack_bin() + " fuse " + s.string() + " --smooth --orientation as-measured -o " +
                      (dir.path() / "smooth_raw.csv").string(),
                  &rc);
  ASSERT_EQ(rc, 0) << raw;

  const double e_causal = wrist_rmse_cm(s / "states.csv", s / "truth.csv");
  const double e_smooth = wrist_rmse_cm(dir.path() / "smooth.csv", s / "truth.csv");
  const double e_raw = wrist_rmse_cm(dir.path() / "smooth_raw.csv", s / "truth.csv");
  std::printf(
      "wrist RMSE: causal %.2f cm, smoothed %.2f cm, smoothed with the orientation as measured %.2f cm\n",
      e_causal, e_smooth, e_raw);
  EXPECT_LT(e_smooth, 1.5);  // the issue's --smooth target
  EXPECT_LT(e_smooth, e_causal);
  EXPECT_LT(e_smooth, e_raw);
}

TEST(FuseCli, a_wrong_flag_or_a_missing_folder_is_said_plainly) {
  armtrack::io::testing::TempDir dir;
  int rc = -1;
  const auto sim = run_command(
      armtrack_bin() + " sim --pattern reach --duration 3 -o " + (dir.path() / "s").string(), &rc);
  ASSERT_EQ(rc, 0) << sim;
  const auto bad =
      run_command(armtrack_bin() + " fuse " + (dir.path() / "s").string() + " --orientation sideways", &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(bad.find("--orientation: expected gyro-aided or as-measured, got 'sideways'"), std::string::npos)
      << bad;
  const auto none =
      run_command(armtrack_bin() + " fuse " + (dir.path() / "s").string() + " --orientation", &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(none.find("got 'nothing'"), std::string::npos) << none;
  const auto method =
      run_command(armtrack_bin() + " fuse " + (dir.path() / "s").string() + " --method kalman", &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(method.find("expected deterministic, inertial, ekf or ekf-lm, got 'kalman'"), std::string::npos)
      << method;
  const auto missing = run_command(armtrack_bin() + " fuse " + (dir.path() / "nope").string(), &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(missing.find("expected a session folder, no such directory"), std::string::npos) << missing;
  EXPECT_FALSE(fs::exists(dir.path() / "s/states.csv"));
}

// `armtrack fuse --lag` as a user runs it (issue #16): the lagged track is well closer to the truth than
// the causal one (reach: no tangent passage left undecided); bad --lag values are refused in plain words.
TEST(FuseCli, lag_writes_the_fixed_lag_track_better_than_the_causal_one) {
  armtrack::io::testing::TempDir dir;
  const fs::path s = dir.path() / "s";
  int rc = -1;
  const auto sim =
      run_command(armtrack_bin() + " sim --pattern reach --seed 3 --duration 25 -o " + s.string(), &rc);
  ASSERT_EQ(rc, 0) << sim;
  const auto causal = run_command(armtrack_bin() + " fuse " + s.string(), &rc);
  ASSERT_EQ(rc, 0) << causal;
  const fs::path lagged = dir.path() / "lagged.csv";
  const auto lag =
      run_command(armtrack_bin() + " fuse " + s.string() + " --lag 0.5 -o " + lagged.string(), &rc);
  ASSERT_EQ(rc, 0) << lag;
  EXPECT_NE(lag.find("--lag"), std::string::npos) << lag;
  EXPECT_NE(lag.find("lagged track: L 0.500 s"), std::string::npos) << lag;
  const double e_causal = wrist_rmse_cm(s / "states.csv", s / "truth.csv");
  const double e_lagged = wrist_rmse_cm(lagged, s / "truth.csv");
  std::printf("wrist RMSE: causal %.2f cm, lagged (L 0.5 s) %.2f cm\n", e_causal, e_lagged);
  EXPECT_LT(e_lagged, 0.6 * e_causal);
  EXPECT_LT(e_lagged, 2.0);  // the lagged target

  for (const std::string bad : {"x", "-1", "nan", "0.5s", "100"}) {
    const auto out = run_command(armtrack_bin() + " fuse " + s.string() + " --lag " + bad, &rc);
    EXPECT_EQ(rc, 2) << bad;
    EXPECT_NE(out.find("--lag: expected seconds \u2265 0, got '" + bad + "'"), std::string::npos) << out;
  }
  const auto both = run_command(armtrack_bin() + " fuse " + s.string() + " --lag 0.5 --smooth", &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(both.find("--smooth and --lag"), std::string::npos) << both;
}
