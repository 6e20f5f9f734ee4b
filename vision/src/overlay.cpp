#include <armtrack/vision/overlay.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace armtrack::vision {

void draw_detection(cv::Mat& bgr, const BandDetection& d, const std::string& status) {
  const cv::Scalar green(0, 220, 0), red(0, 0, 230), white(255, 255, 255);
  char line[160];
  if (d.found) {
    cv::ellipse(bgr, d.ellipse, green, 2, cv::LINE_AA);
    const cv::Point c(static_cast<int>(std::lround(d.centroid_px.x)),
                      static_cast<int>(std::lround(d.centroid_px.y)));
    cv::drawMarker(bgr, c, green, cv::MARKER_CROSS, 14, 2, cv::LINE_AA);
    std::snprintf(line, sizeof line, "band found, confidence %.2f", d.confidence);
  } else {
    std::snprintf(line, sizeof line, "band not found: is the wrist band in view?");
  }
  std::string text = line;
  if (!status.empty()) text += "   " + status;
  // A dark strip behind the text keeps it readable on any background.
  const int h = 26;
  cv::rectangle(bgr, cv::Rect(0, 0, bgr.cols, std::min(h, bgr.rows)), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(bgr, text, cv::Point(8, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, d.found ? white : red, 1,
              cv::LINE_AA);
}

void draw_lookalikes(cv::Mat& bgr, const std::vector<ColourRegion>& lookalikes) {
  const cv::Scalar orange(0, 140, 255);
  for (const auto& r : lookalikes) {
    cv::rectangle(bgr, r.box_px, orange, 2, cv::LINE_AA);
    const cv::Point at(r.box_px.x, std::max(r.box_px.y - 5, 36));
    cv::putText(bgr, "same colour as the band", at, cv::FONT_HERSHEY_SIMPLEX, 0.4, orange, 1, cv::LINE_AA);
  }
}

void draw_gate(cv::Mat& bgr, const ImageGate& gate) {
  cv::ellipse(bgr, gate.ellipse(), cv::Scalar(255, 200, 0), 1, cv::LINE_AA);
}

}  // namespace armtrack::vision
