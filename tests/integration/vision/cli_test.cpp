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

namespace {

// detections.csv against wrist_px.csv (frame,t,u,v,occluded,band_u,band_v,band_px,lookalike x,y,w,h):
// the median distance to the wrist, detections on the look-alike, hidden frames with a detection.
struct TrackScore {
  double median_px = 1e9;
  int on_lookalike = 0, hidden = 0, hidden_found = 0, found = 0;
};

TrackScore score_track(const fs::path& detections, const fs::path& wrist_px) {
  const auto d = rows(detections), w = rows(wrist_px);
  TrackScore s;
  std::vector<double> err;
  for (std::size_t k = 0; k < d.size() && k < w.size(); ++k) {
    const bool found = d[k].size() >= 3 && !d[k][1].empty();
    if (w[k][4] == "1") {
      ++s.hidden;
      s.hidden_found += found ? 1 : 0;
      continue;
    }
    if (!found) continue;
    ++s.found;
    const double u = std::stod(d[k][1]), v = std::stod(d[k][2]);
    err.push_back(std::hypot(u - std::stod(w[k][2]), v - std::stod(w[k][3])));
    if (w[k].size() >= 12 && !w[k][8].empty()) {
      const double x = std::stod(w[k][8]), y = std::stod(w[k][9]);
      if (u >= x - 3 && u <= x + std::stod(w[k][10]) + 3 && v >= y - 3 && v <= y + std::stod(w[k][11]) + 3)
        ++s.on_lookalike;
    }
  }
  if (!err.empty()) {
    std::nth_element(err.begin(), err.begin() + static_cast<long>(err.size() / 2), err.end());
    s.median_px = err[err.size() / 2];
  }
  return s;
}

}  // namespace

TEST(VisionCli, track_follows_the_marked_band_beside_a_lookalike_with_and_without_states) {
  armtrack::io::testing::TempDir dir;
  const auto s = dir.path() / "s";
  int rc = -1;
  const auto sim = run_command(armtrack_cmd() + " sim --pattern circle --duration 6 -o " + s.string(), &rc);
  ASSERT_EQ(rc, 0) << sim;
  const auto render =
      run_command(armtrack_cmd() + " render " + s.string() + " --scene lookalike-hidden", &rc);
  ASSERT_EQ(rc, 0) << render;
  const auto w = rows(s / "wrist_px.csv");
  ASSERT_GT(w.size(), 100u);
  ASSERT_FALSE(w[0][8].empty()) << "no look-alike in view";
  const int cx = std::stoi(w[0][8]) + std::stoi(w[0][10]) / 2,
            cy = std::stoi(w[0][9]) + std::stoi(w[0][11]) / 2;
  const std::string video = (s / "video.avi").string(), frames = (s / "frames.csv").string();

  // From the user's marks, without the fusion.
  const auto det = dir.path() / "detections.csv";
  const auto band = dir.path() / "band.yaml";
  const auto said = run_command(armtrack_cmd() + " track " + video + " --frames " + frames +
                                    " --colour-samples " + (s / "colour_samples.csv").string() +
                                    " --save-model " + band.string() + " -o " + det.string(),
                                &rc);
  ASSERT_EQ(rc, 0) << said;
  // The look-alike is named where it is (its box's centre, give or take the search's half resolution).
  const auto at = said.find("another object of the band's colour is in view at (");
  ASSERT_NE(at, std::string::npos) << said;
  int x = 0, y = 0;
  ASSERT_EQ(std::sscanf(said.c_str() + at + 50, "(%d, %d)", &x, &y), 2) << said;
  EXPECT_LE(std::abs(x - cx), 3) << said;
  EXPECT_LE(std::abs(y - cy), 3) << said;
  auto sc = score_track(det, s / "wrist_px.csv");
  EXPECT_EQ(sc.on_lookalike, 0) << said;
  EXPECT_GE(sc.hidden, 20);
  EXPECT_LE(sc.hidden_found, sc.hidden / 20) << "detections while the band was hidden";
  EXPECT_LT(sc.median_px, 3.0);
  EXPECT_GT(sc.found, static_cast<int>(w.size()) - sc.hidden - 6);
  EXPECT_TRUE(cv::FileStorage(band.string(), cv::FileStorage::READ)["band_box_px"].isSeq())
      << "no saved region";

  // From the saved model's region, with the fusion's states as the gate.
  const auto states = dir.path() / "states.csv";
  const auto fused = run_command(armtrack_cmd() + " fuse " + s.string() + " -o " + states.string(), &rc);
  ASSERT_EQ(rc, 0) << fused;
  const auto det2 = dir.path() / "detections2.csv";
  const auto gated =
      run_command(armtrack_cmd() + " track " + video + " --frames " + frames + " --model " + band.string() +
                      " --camera " + (s / "camera.yaml").string() + " --subject " +
                      (s / "subject.yaml").string() + " --states " + states.string() + " -o " + det2.string(),
                  &rc);
  ASSERT_EQ(rc, 0) << gated;
  EXPECT_NE(gated.find("the fusion's gate covered"), std::string::npos) << gated;
  EXPECT_NE(gated.find("another object of the band's colour"), std::string::npos) << gated;
  sc = score_track(det2, s / "wrist_px.csv");
  EXPECT_EQ(sc.on_lookalike, 0) << gated;
  EXPECT_LE(sc.hidden_found, sc.hidden / 20) << gated;
  EXPECT_LT(sc.median_px, 3.0) << gated;

  // The gate needs the camera to project the wrist: said plainly.
  const auto refused =
      run_command(armtrack_cmd() + " track " + video + " --frames " + frames + " --model " + band.string() +
                      " --states " + states.string() + " -o " + det2.string(),
                  &rc);
  EXPECT_EQ(rc, 2) << refused;
  EXPECT_NE(refused.find("--states needs --camera"), std::string::npos) << refused;
}
