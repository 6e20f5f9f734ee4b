#pragma once
// Rendered test videos for the vision benchmark: a synthetic session rendered, written as MJPG and
// tracked back from the file, scored against the projected wrist.
#include <armtrack/vision/offline.hpp>
#include <armtrack/vision/scene.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace armtrack::bench {

struct RenderedVideo {
  std::filesystem::path video;
  std::vector<vision::FrameTime> times;
  std::vector<vision::ColourSample> samples;
  std::vector<cv::Point2d> wrist_px;
  std::vector<bool> occluded;
  std::vector<std::vector<cv::Rect>> lookalikes;  ///< per frame, the look-alikes in view
  std::vector<Eigen::Vector3d> wrist_W;           ///< per frame, the true wrist, m (IMU earth frame)
};

/// Renders `frames` frames of a synthetic motion at 25 Hz with lighting drift into dir/NAME.avi: two
/// occlusion gaps of 15 frames, or for kLookalikeHidden the band hidden for 1 s in the middle, and
/// the scene's look-alikes.
RenderedVideo render_video(const std::filesystem::path& dir, const std::string& motion, int frames,
                           std::uint64_t seed, vision::SceneKind scene = vision::SceneKind::kDefault);

struct Score {
  std::vector<double> errors_px;          ///< visible frames with a detection
  std::vector<cv::Point2d> error_vec_px;  ///< the same, detection - projected wrist
  int visible = 0, visible_lost = 0;
  int occluded = 0, occluded_none = 0;
  int worst_reacquire_frames = 0;  ///< frames after a gap before the first detection
  int on_lookalike = 0;            ///< detections on a look-alike (inside its box)
};

Score score(const RenderedVideo& v, const vision::OfflineTrack& track);
double quantile(std::vector<double> v, double q);
/// Mean error vector (the bias, a constant offset) and per-axis standard deviation (the noise).
void bias_and_spread(const std::vector<cv::Point2d>& e, cv::Point2d& mean, cv::Point2d& sd);

}  // namespace armtrack::bench
