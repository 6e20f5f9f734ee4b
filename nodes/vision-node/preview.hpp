#pragma once
// The vision node's optional preview window: the camera image, the band, the look-alikes and the
// fusion's gate. Without a display it says so once and the node runs on without it.
#include <armtrack/vision/overlay.hpp>

#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace armtrack::vision_node {

class Preview {
 public:
  explicit Preview(bool wanted);
  ~Preview();
  Preview(const Preview&) = delete;
  Preview& operator=(const Preview&) = delete;
  void show(const cv::Mat& bgr, const vision::BandDetection& d, double fps,
            const std::vector<vision::ColourRegion>& lookalikes,
            const std::optional<vision::ImageGate>& gate);

 private:
  static bool window_opens();
  static constexpr const char* kWindow = "armtrack vision (Esc closes this window)";
  bool on_ = false;
  cv::Mat canvas_;
};

}  // namespace armtrack::vision_node
