#pragma once
// What the vision node's preview window shows: the tracked band drawn on the camera image, so that a
// carer setting the camera up can see at a glance whether the band is found.
#include <armtrack/vision/tracker.hpp>

#include <opencv2/core.hpp>

#include <string>

namespace armtrack::vision {

/// Draws `d` on `bgr` in place: the ellipse and a cross at the band centre in green when found,
/// and a top line in plain words ("band found, confidence 0.83" / "band not found").
/// `status` (e.g. "25 frames/s") is appended to the top line.
void draw_detection(cv::Mat& bgr, const BandDetection& d, const std::string& status = {});

}  // namespace armtrack::vision
