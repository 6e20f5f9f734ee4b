#pragma once
// What the vision node's preview window shows: the tracked band drawn on the camera image, so that a
// carer setting the camera up can see at a glance whether the band is found.
#include <armtrack/vision/lookalikes.hpp>
#include <armtrack/vision/tracker.hpp>
#include <armtrack/vision/wrist_gate.hpp>

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace armtrack::vision {

/// Draws `d` on `bgr` in place: the ellipse and a cross at the band centre in green when found,
/// and a top line in plain words ("band found, confidence 0.83" / "band not found").
/// `status` (e.g. "25 frames/s") is appended to the top line.
void draw_detection(cv::Mat& bgr, const BandDetection& d, const std::string& status = {});

/// Outlines each look-alike (another object of the band's colour, lookalikes.hpp) in orange with
/// "same colour as the band" beside it, so the carer sees what to move out of view.
void draw_lookalikes(cv::Mat& bgr, const std::vector<ColourRegion>& lookalikes);

/// The fusion's gate (where the band is expected) as a thin ellipse.
void draw_gate(cv::Mat& bgr, const ImageGate& gate);

}  // namespace armtrack::vision
