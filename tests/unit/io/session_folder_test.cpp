// Round trips of every session-folder file: what is written is read back exactly.
#include <gtest/gtest.h>
#include <armtrack/io/session_folder.hpp>

#include "test_dir.hpp"

namespace armtrack::io {
namespace {

using testing::TempDir;

est::CameraModel sample_camera() {
  est::CameraModel cam;
  cam.K << 601.5, 0.0, 319.25, 0.0, 598.75, 241.5, 0.0, 0.0, 1.0;
  cam.dist << -0.05, 0.012, 0.0004, -0.0003, 0.001;
  cam.R_cw = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, -1.0, 0.4).normalized()).toRotationMatrix();
  cam.t_cw = Eigen::Vector3d(0.1, -0.2, 2.05);
  return cam;
}

TEST(SessionFolder, imu_rows_round_trip_exactly) {
  TempDir dir;
  std::vector<est::ImuMeasurement> rows(3);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].t = 0.01 * static_cast<double>(i) + 1e-7;
    rows[i].q_W_B = Eigen::Quaterniond(
        Eigen::AngleAxisd(0.1 * static_cast<double>(i) + 0.2, Eigen::Vector3d(1, 2, 3).normalized()));
    rows[i].f_B = Eigen::Vector3d(0.1, -9.81, 1.0 / 3.0);
    rows[i].omega_B = Eigen::Vector3d(1e-5, -2.5, 3.14159);
  }
  rows[1].m_B = Eigen::Vector3d(0.3, 0.1, -0.4);
  write_imu_csv(dir.path() / "imu.csv", rows);
  const auto back = read_imu_csv(dir.path() / "imu.csv");
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(back[i].t, rows[i].t);
    EXPECT_NEAR(back[i].q_W_B.angularDistance(rows[i].q_W_B), 0.0, 1e-12);
    EXPECT_EQ(back[i].f_B, rows[i].f_B);
    EXPECT_EQ(back[i].omega_B, rows[i].omega_B);
    EXPECT_EQ(back[i].m_B.has_value(), rows[i].m_B.has_value());
  }
  EXPECT_EQ(*back[1].m_B, *rows[1].m_B);
}

TEST(SessionFolder, detections_keep_occluded_rows_empty) {
  TempDir dir;
  std::vector<est::PixelDetection> rows(3);
  rows[0] = {0.0, Eigen::Vector2d(320.5, 240.25)};
  rows[1] = {0.04, std::nullopt};
  rows[2] = {0.08, Eigen::Vector2d(-3.0, 1000.0)};
  write_detections_csv(dir.path() / "detections.csv", rows);
  const auto back = read_detections_csv(dir.path() / "detections.csv");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(*back[0].uv_px, *rows[0].uv_px);
  EXPECT_FALSE(back[1].uv_px.has_value());
  EXPECT_EQ(back[1].t, 0.04);
  EXPECT_EQ(*back[2].uv_px, *rows[2].uv_px);
}

TEST(SessionFolder, camera_and_subject_yaml_round_trip) {
  TempDir dir;
  const auto cam = sample_camera();
  write_camera_yaml(dir.path() / "camera.yaml", cam);
  const auto cam2 = read_camera_yaml(dir.path() / "camera.yaml");
  EXPECT_EQ(cam2.image_width, 640);
  EXPECT_EQ(cam2.image_height, 480);
  EXPECT_TRUE(cam2.K.isApprox(cam.K, 1e-15));
  EXPECT_TRUE(cam2.dist.isApprox(cam.dist, 1e-15));
  EXPECT_TRUE(cam2.R_cw.isApprox(cam.R_cw, 1e-12));
  EXPECT_TRUE(cam2.t_cw.isApprox(cam.t_cw, 1e-15));

  est::Subject s;
  s.upper_arm_length = 0.31;
  s.forearm_length = 0.27;
  s.p_shoulder_W = Eigen::Vector3d(0.1, 0.2, 1.4);
  s.imu_segment = est::ImuSegment::kUpperArm;
  s.side = est::Side::kLeft;
  s.forward_W = Eigen::Vector3d(1.0, 1.0, 0.0).normalized();
  write_subject_yaml(dir.path() / "subject.yaml", s);
  const auto s2 = read_subject_yaml(dir.path() / "subject.yaml");
  EXPECT_EQ(s2.upper_arm_length, 0.31);
  EXPECT_EQ(s2.forearm_length, 0.27);
  EXPECT_TRUE(s2.p_shoulder_W.isApprox(s.p_shoulder_W, 1e-15));
  EXPECT_EQ(s2.imu_segment, est::ImuSegment::kUpperArm);
  EXPECT_EQ(s2.side, est::Side::kLeft);
  EXPECT_TRUE(s2.forward_W.isApprox(s.forward_W, 1e-12));
}

TEST(SessionFolder, subject_optional_keys_default_to_right_arm_facing_y) {
  TempDir dir;
  const auto p = dir.write("subject.yaml",
                           "%YAML:1.0\n---\nupper_arm_length: 0.3\nforearm_length: 0.25\n"
                           "shoulder: [0.0, 0.0, 1.3]\nimu_segment: forearm\n");
  const auto s = read_subject_yaml(p);
  EXPECT_EQ(s.side, est::Side::kRight);
  EXPECT_EQ(s.forward_W, Eigen::Vector3d::UnitY());
  EXPECT_EQ(s.imu_segment, est::ImuSegment::kForearm);
  EXPECT_EQ(s.p_shoulder_W.z(), 1.3);
}

TEST(SessionFolder, states_round_trip_with_the_fixed_header_first) {
  TempDir dir;
  est::ArmEstimate e;
  e.t = 1.25;
  e.p_wrist_W = {0.1, 0.2, 0.3};
  e.p_elbow_W = {0.4, 0.5, 0.6};
  e.p_shoulder_W = {0.0, 0.0, 1.4};
  e.v_wrist_W = {-1.0, 2.0, 0.5};
  e.cov_wrist_W << 1e-4, 2e-6, 3e-6, 2e-6, 5e-4, 6e-6, 3e-6, 6e-6, 7e-4;
  e.angles = {45.0, 30.0, 60.0, -10.0};
  e.mode = est::Mode::kOccluded;
  e.vision_used = true;
  e.outlier_rejected = true;
  e.constraint_residual_m = 0.002;
  e.cov_elbow_W << 2e-4, 1e-6, -4e-6, 1e-6, 3e-4, 5e-6, -4e-6, 5e-6, 9e-4;
  e.ambiguous = true;
  auto e2 = e;
  e2.t = 1.26;
  e2.mode = est::Mode::kDeterministic;
  write_states_csv(dir.path() / "states.csv", {e, e2});
  EXPECT_EQ(states_csv_header().rfind(
                "t,wx,wy,wz,ex,ey,ez,flexion_deg,elevation_deg,plane_deg,rotation_deg,mode,", 0),
            0u);
  const auto back = read_states_csv(dir.path() / "states.csv");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].t, e.t);
  EXPECT_EQ(back[0].p_wrist_W, e.p_wrist_W);
  EXPECT_EQ(back[0].p_elbow_W, e.p_elbow_W);
  EXPECT_EQ(back[0].p_shoulder_W, e.p_shoulder_W);
  EXPECT_EQ(back[0].v_wrist_W, e.v_wrist_W);
  EXPECT_EQ(back[0].cov_wrist_W, e.cov_wrist_W);
  EXPECT_EQ(back[0].angles.shoulder_plane_deg, 60.0);
  EXPECT_EQ(back[0].mode, est::Mode::kOccluded);
  EXPECT_EQ(back[1].mode, est::Mode::kDeterministic);
  EXPECT_TRUE(back[0].vision_used);
  EXPECT_TRUE(back[0].outlier_rejected);
  EXPECT_EQ(back[0].constraint_residual_m, 0.002);
  EXPECT_EQ(back[0].cov_elbow_W, e.cov_elbow_W);
  EXPECT_TRUE(back[0].ambiguous);
}

TEST(SessionFolder, states_reader_accepts_only_the_fixed_columns) {
  TempDir dir;
  const auto p = dir.write("states.csv",
                           "t,wx,wy,wz,ex,ey,ez,flexion_deg,elevation_deg,plane_deg,rotation_deg,mode\n"
                           "0.5,1,2,3,4,5,6,7,8,9,10,inertial\n");
  const auto s = read_states_csv(p);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].mode, est::Mode::kInertial);
  EXPECT_EQ(s[0].angles.shoulder_rotation_deg, 10.0);
}

TEST(SessionFolder, reads_columns_in_any_order_ignoring_extras_and_renormalises_quaternion) {
  TempDir dir;
  const auto p = dir.write("imu.csv",
                           "temp,gz,gy,gx,az,ay,ax,qz,qy,qx,qw,t\r\n"
                           "21.5,3,2,1,9.81,0,0,0,0,0,1.005,0.5\r\n"
                           "21.5,3,2,1,9.81,0,0,0,0,0,0.995,0.51\r\n\r\n");
  const auto rows = read_imu_csv(p);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].t, 0.5);
  EXPECT_DOUBLE_EQ(rows[0].q_W_B.norm(), 1.0);
  EXPECT_EQ(rows[0].f_B, Eigen::Vector3d(0, 0, 9.81));
  EXPECT_EQ(rows[1].omega_B, Eigen::Vector3d(1, 2, 3));
}

TEST(SessionFolder, whole_folder_round_trips_and_truth_is_optional) {
  TempDir dir;
  SessionFolder s;
  s.imu.resize(2);
  s.imu[1].t = 0.01;
  s.detections = {{0.0, Eigen::Vector2d(1, 2)}};
  s.camera = sample_camera();
  write_session_folder(dir.path() / "session", s);
  auto back = read_session_folder(dir.path() / "session");
  EXPECT_EQ(back.imu.size(), 2u);
  EXPECT_EQ(back.detections.size(), 1u);
  EXPECT_TRUE(back.truth.empty());
  s.truth = {{0.0, {0, 0, 1.4}, {0.3, 0, 1.4}, {0.55, 0, 1.4}}};
  write_session_folder(dir.path() / "session", s);
  back = read_session_folder(dir.path() / "session");
  ASSERT_EQ(back.truth.size(), 1u);
  EXPECT_EQ(back.truth[0].p_wrist_W, Eigen::Vector3d(0.55, 0, 1.4));
  EXPECT_TRUE(read_session_folder(dir.path() / "session", /*with_truth=*/false).truth.empty());
}

TEST(SessionFolder, states_larger_than_the_writers_chunk_round_trip_whole) {
  // The writer writes in chunks of 1 MB: 20,000 rows (about 8 MB) span several.
  TempDir dir;
  std::vector<est::ArmEstimate> rows(20000);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].t = 0.01 * static_cast<double>(i + 1);
    rows[i].p_wrist_W = {0.1 / static_cast<double>(i + 1), 0.2, 0.3};
    rows[i].cov_wrist_W = Eigen::Matrix3d::Identity() * 1e-4;
  }
  write_states_csv(dir.path() / "states.csv", rows);
  const auto back = read_states_csv(dir.path() / "states.csv");
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); i += 997) {
    EXPECT_EQ(back[i].t, rows[i].t);
    EXPECT_EQ(back[i].p_wrist_W, rows[i].p_wrist_W);
  }
  EXPECT_EQ(back.back().t, rows.back().t);
}

}  // namespace
}  // namespace armtrack::io
