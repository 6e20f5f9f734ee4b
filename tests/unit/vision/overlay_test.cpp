#include <armtrack/vision/overlay.hpp>

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

using namespace armtrack::vision;

namespace {

// Pixels that differ between two images, inside `r`.
int changed(const cv::Mat& a, const cv::Mat& b, const cv::Rect& r) {
  cv::Mat diff;
  cv::absdiff(a(r), b(r), diff);
  cv::Mat grey;
  cv::cvtColor(diff, grey, cv::COLOR_BGR2GRAY);
  return cv::countNonZero(grey);
}

}  // namespace

TEST(Overlay, found_band_is_marked_at_its_centre_and_named_in_the_top_line) {
  const cv::Mat blank(240, 320, CV_8UC3, cv::Scalar(90, 90, 90));
  cv::Mat img = blank.clone();
  BandDetection d;
  d.found = true;
  d.centroid_px = {200, 150};
  d.ellipse = cv::RotatedRect({200, 150}, {40, 20}, 30);
  d.confidence = 0.8;
  draw_detection(img, d, "25 frames/s");
  EXPECT_GT(changed(img, blank, cv::Rect(193, 143, 15, 15)), 20) << "no mark at the band centre";
  EXPECT_GT(changed(img, blank, cv::Rect(0, 0, 320, 26)), 100) << "no status line";
  EXPECT_EQ(changed(img, blank, cv::Rect(0, 60, 100, 100)), 0) << "drawn away from the band";
}

TEST(Overlay, lost_band_draws_no_mark_only_the_message) {
  const cv::Mat blank(240, 320, CV_8UC3, cv::Scalar(90, 90, 90));
  cv::Mat img = blank.clone();
  BandDetection d;  // found = false
  d.centroid_px = {200, 150};
  draw_detection(img, d);
  EXPECT_EQ(changed(img, blank, cv::Rect(0, 30, 320, 210)), 0) << "a mark drawn for a lost band";
  EXPECT_GT(changed(img, blank, cv::Rect(0, 0, 320, 26)), 100) << "no 'band not found' line";
}

TEST(Overlay, lookalikes_are_outlined_where_they_are) {
  const cv::Mat blank(240, 320, CV_8UC3, cv::Scalar(90, 90, 90));
  cv::Mat img = blank.clone();
  draw_lookalikes(img, {{{200, 120, 40, 30}, {220.0, 135.0}, 1000.0, 200.0}});
  EXPECT_GT(changed(img, blank, cv::Rect(198, 118, 44, 4)), 60) << "no outline along the box's top";
  EXPECT_EQ(changed(img, blank, cv::Rect(205, 125, 30, 20)), 0) << "drawn over the object itself";
  EXPECT_EQ(changed(img, blank, cv::Rect(0, 160, 180, 80)), 0) << "drawn away from it";
}
