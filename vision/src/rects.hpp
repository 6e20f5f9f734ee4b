#pragma once
// Rectangle helpers of the tracker's two source files.
#include <opencv2/core.hpp>

namespace armtrack::vision::detail {

/// `r` grown by `margin` on every side, clipped to the image.
inline cv::Rect grow(const cv::Rect& r, int margin, const cv::Size& size) {
  return cv::Rect(r.x - margin, r.y - margin, r.width + 2 * margin, r.height + 2 * margin) &
         cv::Rect(0, 0, size.width, size.height);
}

/// True when `box` touches an edge of `roi` that is not the image's.
inline bool runs_out(const cv::Rect& box, const cv::Rect& roi, const cv::Size& image) {
  return (box.x <= roi.x && roi.x > 0) || (box.y <= roi.y && roi.y > 0) ||
         (box.br().x >= roi.br().x && roi.br().x < image.width) ||
         (box.br().y >= roi.br().y && roi.br().y < image.height);
}

}  // namespace armtrack::vision::detail
