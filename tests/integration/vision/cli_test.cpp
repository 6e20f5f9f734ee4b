// The vision commands of issue 4 as a user runs them: armtrack calibrate intrinsics on OpenCV's own
// chessboards, armtrack calibrate extrinsics on a rendered ArUco patch of known pose, and
// armtrack sim --video -> armtrack track.
#include <armtrack/io/session_folder.hpp>
#include <armtrack/vision/patch_pose.hpp>
#include <armtrack/vision/synthetic.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include "common/process.hpp"
#include "test_dir.hpp"

using armtrack::testing::run_command;

using namespace armtrack;
namespace fs = std::filesystem;

namespace {

std::string armtrack_cmd() {
  const char* bin = std::getenv("ARMTRACK_BIN_DIR");
  return bin ? std::string(bin) + "/armtrack" : std::string("armtrack");
}

// Rows of a CSV after its header, split at commas.
std::vector<std::vector<std::string>> rows(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<std::string>> out;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    out.push_back(cells);
  }
  return out;
}

}  // namespace

TEST(VisionCli, calibrate_intrinsics_on_opencv_chessboards_writes_camera_yaml) {
  const fs::path data = "/usr/share/doc/opencv-doc/examples/data";
  std::string images;
  for (int i = 1; i <= 14; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "left%02d.jpg", i);
    const auto f = data / name;
    if (fs::exists(f)) images.append(" ").append(f.string());
  }
  if (images.empty()) GTEST_SKIP() << "opencv-doc's left*.jpg are not installed (tools/install-deps.sh)";
  armtrack::io::testing::TempDir dir;
  const auto out = dir.path() / "camera.yaml";
  int rc = -1;
  const auto said = run_command(
      armtrack_cmd() + " calibrate intrinsics --board 9x6 --square 0.025" + images + " -o " + out.string(),
      &rc);
  ASSERT_EQ(rc, 0) << said;
  EXPECT_NE(said.find("RMS"), std::string::npos) << said;
  const auto cam = io::read_camera_yaml(out);
  // OpenCV's reference for these images (left_intrinsics.yml): fx = fy = 535.9, cx 342.3, cy 235.6.
  EXPECT_NEAR(cam.K(0, 0), 535.9, 0.01 * 535.9);
  EXPECT_NEAR(cam.K(1, 1), 535.9, 0.01 * 535.9);
  EXPECT_NEAR(cam.K(0, 2), 342.3, 0.01 * 342.3);
  EXPECT_NEAR(cam.K(1, 2), 235.6, 0.01 * 235.6);
}

TEST(VisionCli, calibrate_extrinsics_on_a_rendered_patch_gives_its_pose) {
  armtrack::io::testing::TempDir dir;
  est::CameraModel cam = vision::reference_webcam();
  cam.R_cw.setIdentity();
  cam.t_cw.setZero();
  io::write_camera_yaml(dir.path() / "intrinsics.yaml", cam);
  vision::PatchOptions patch;
  patch.side_m = 0.08;
  cv::Matx33d Rx, Ry;  // the pose of the PatchPose unit test, tilted 20 and -15 deg, facing the camera
  cv::Rodrigues(cv::Vec3d(20 * CV_PI / 180, 0, 0), Rx);
  cv::Rodrigues(cv::Vec3d(0, -15 * CV_PI / 180, 0), Ry);
  const cv::Matx33d R_cp = Rx * Ry * cv::Matx33d(1, 0, 0, 0, -1, 0, 0, 0, -1);
  const cv::Vec3d t_cp(0.03, -0.02, 0.5);
  cv::imwrite((dir.path() / "patch.png").string(), vision::render_patch_view(cam, R_cp, t_cp, patch, 0));
  int rc = -1;
  const auto out = dir.path() / "camera.yaml";
  const auto said = run_command(armtrack_cmd() + " calibrate extrinsics --camera " +
                                    (dir.path() / "intrinsics.yaml").string() + " --image " +
                                    (dir.path() / "patch.png").string() +
                                    " --patch-size 0.08 --imu-quat 1,0,0,0 -o " + out.string(),
                                &rc);
  ASSERT_EQ(rc, 0) << said;
  const auto got = io::read_camera_yaml(out);
  // IMU frame = earth frame (identity quaternion): the world is the patch frame, so the camera pose
  // of the world is the patch pose. 1 mm and 0.2 deg at 0.5 m, as the issue asks of the PnP.
  EXPECT_LT((got.t_cw - Eigen::Vector3d(t_cp[0], t_cp[1], t_cp[2])).norm() * 1e3, 1.0) << said;
  Eigen::Matrix3d R_true;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R_true(r, c) = R_cp(r, c);
  const double angle = Eigen::AngleAxisd(got.R_cw * R_true.transpose()).angle() * 180.0 / M_PI;
  EXPECT_LT(angle, 0.2) << said;
  EXPECT_NEAR((got.K - cam.K).norm(), 0.0, 1e-9);  // the intrinsics are carried over
}

TEST(VisionCli, sim_video_then_track_writes_detections_near_the_wrist) {
  armtrack::io::testing::TempDir dir;
  const auto s = dir.path() / "s";
  int rc = -1;
  const auto sim =
      run_command(armtrack_cmd() + " sim --pattern reach --duration 3 --video -o " + s.string(), &rc);
  ASSERT_EQ(rc, 0) << sim;
  for (const char* f : {"video.avi", "frames.csv", "colour_samples.csv", "wrist_px.csv"})
    ASSERT_TRUE(fs::exists(s / f)) << f << "\n" << sim;
  const auto det = dir.path() / "detections.csv";
  const auto said = run_command(armtrack_cmd() + " track " + (s / "video.avi").string() + " --frames " +
                                    (s / "frames.csv").string() + " --colour-samples " +
                                    (s / "colour_samples.csv").string() + " -o " + det.string(),
                                &rc);
  ASSERT_EQ(rc, 0) << said;
  const auto d = rows(det), w = rows(s / "wrist_px.csv");  // t,u,v and frame,t,u,v,occluded,...
  ASSERT_EQ(d.size(), w.size()) << said;
  std::vector<double> err;
  for (std::size_t k = 0; k < d.size(); ++k) {
    if (w[k][4] == "1" || d[k].size() < 3 || d[k][1].empty()) continue;  // hidden, or no detection
    err.push_back(
        std::hypot(std::stod(d[k][1]) - std::stod(w[k][2]), std::stod(d[k][2]) - std::stod(w[k][3])));
  }
  ASSERT_GT(err.size(), d.size() * 8 / 10) << said;
  std::nth_element(err.begin(), err.begin() + static_cast<long>(err.size() / 2), err.end());
  EXPECT_LT(err[err.size() / 2], 3.0) << "median distance to the projected wrist, px";
}
