#include <armtrack/vision/camera_device.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

using namespace armtrack::vision;
namespace fs = std::filesystem;

TEST(CameraDevice, missing_device_says_there_is_no_camera_and_how_to_list_them) {
  const std::string p = camera_problem("/dev/video-armtrack-none");
  EXPECT_NE(p.find("there is no camera at /dev/video-armtrack-none"), std::string::npos) << p;
  EXPECT_NE(p.find("ls /dev/video*"), std::string::npos) << p;
}

TEST(CameraDevice, a_file_or_folder_is_not_a_camera_device) {
  const fs::path file = fs::temp_directory_path() / ("armtrack-not-a-camera-" + std::to_string(::getpid()));
  std::ofstream(file) << "x";
  EXPECT_NE(camera_problem(file.string()).find("is not a camera device"), std::string::npos);
  EXPECT_NE(camera_problem(fs::temp_directory_path().string()).find("is not a camera device"),
            std::string::npos);
  fs::remove(file);
}

TEST(CameraDevice, a_usable_character_device_has_no_problem_but_may_still_not_be_a_camera) {
  // /dev/null: a character device anyone may open, so nothing is wrong with the path itself ...
  EXPECT_EQ(camera_problem("/dev/null"), "");
  // ... and when OpenCV still cannot open it, the message says what else it can be.
  const std::string f = camera_open_failure("/dev/null");
  EXPECT_NE(f.find("/dev/null cannot be used as a camera"), std::string::npos) << f;
  EXPECT_NE(f.find("another program"), std::string::npos) << f;
  // A path problem is said as such, not as "cannot be used".
  EXPECT_EQ(camera_open_failure("/dev/video-armtrack-none"), camera_problem("/dev/video-armtrack-none"));
}
