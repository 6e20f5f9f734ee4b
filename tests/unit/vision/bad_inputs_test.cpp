#include <armtrack/vision/colour_model.hpp>
#include <armtrack/vision/frames_csv.hpp>
#include <armtrack/vision/offline.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>

using namespace armtrack::vision;
namespace fs = std::filesystem;

namespace {

fs::path temp(const std::string& name) { return fs::temp_directory_path() / ("armtrack_vision_" + name); }

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const VisionError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(BadInputs, unreadable_video_names_the_file) {
  const auto missing = temp("missing.avi");
  EXPECT_NE(error_of([&] { (void)open_video(missing); }).find(missing.string()), std::string::npos);
  const auto text = temp("not_a_video.avi");
  std::ofstream(text) << "this is not a video\n";
  const auto msg = error_of([&] {
    auto cap = open_video(text);
    (void)track_video(text, {{0, 0.0}}, ColourModel{{}, cv::Mat::ones(30, 8, CV_32F), {}, 1, {}, 0.0}, {});
  });
  EXPECT_NE(msg.find("not_a_video.avi"), std::string::npos) << msg;
  fs::remove(text);
}

TEST(BadInputs, missing_frames_file_is_an_error) {
  const auto msg = error_of([] { (void)read_frames_csv(temp("no_frames.csv")); });
  EXPECT_NE(msg.find("no_frames.csv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot open"), std::string::npos) << msg;
}

TEST(BadInputs, malformed_frames_file_names_line_and_column) {
  const auto f = temp("frames_bad.csv");
  std::ofstream(f) << "frame,t\n0,0.00\n1,abc\n";
  const auto msg = error_of([&] { (void)read_frames_csv(f); });
  EXPECT_NE(msg.find("frames_bad.csv:3:3"), std::string::npos) << msg;
  std::ofstream(f) << "frame,t\n0,0.04\n1,0.02\n";
  EXPECT_NE(error_of([&] { (void)read_frames_csv(f); }).find("increasing"), std::string::npos);
  std::ofstream(f) << "frame,time\n0,0.04\n";
  EXPECT_NE(error_of([&] { (void)read_frames_csv(f); }).find("expected header 'frame,t'"), std::string::npos);
  fs::remove(f);
}

TEST(BadInputs, sample_outside_the_image_is_an_error) {
  ColourModelBuilder b;
  const cv::Mat img(480, 640, CV_8UC3, cv::Scalar(0, 200, 0));
  const auto msg = error_of([&] { b.add(img, {{700.0, 20.0}}, 12); });
  EXPECT_NE(msg.find("frame 12"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(700, 20)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("640x480"), std::string::npos) << msg;
}

TEST(BadInputs, sample_past_the_end_of_the_video_is_an_error) {
  const auto video = temp("short.avi");
  {
    auto w = open_mjpeg_writer(video, 25.0, {64, 48});
    for (int i = 0; i < 3; ++i) w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 200, 0)));
  }
  const auto msg = error_of([&] { (void)model_from_video(video, {{10, {5.0, 5.0}}}); });
  EXPECT_NE(msg.find("frame 10"), std::string::npos) << msg;
  EXPECT_NE(msg.find("ends after 3"), std::string::npos) << msg;
  fs::remove(video);
}

TEST(BadInputs, grey_samples_give_a_clear_error) {
  ColourModelBuilder b;
  b.add(cv::Mat(48, 64, CV_8UC3, cv::Scalar(128, 128, 128)), {{10.0, 10.0}}, 0);
  EXPECT_NE(error_of([&] { (void)b.build(); }).find("saturated"), std::string::npos);
}
