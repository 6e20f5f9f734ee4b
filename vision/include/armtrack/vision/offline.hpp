#pragma once
// Offline tracking of a video file (`armtrack track`, the benchmark, the tests): colour model from the
// sample points, then the tracker over every frame, with the frames.csv exposure times.
#include <armtrack/estimator/types.hpp>
#include <armtrack/vision/colour_model.hpp>
#include <armtrack/vision/frames_csv.hpp>
#include <armtrack/vision/tracker.hpp>
#include <armtrack/vision/wrist_gate.hpp>

#include <opencv2/videoio.hpp>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace armtrack::vision {

/// Opens a video for reading; throws VisionError naming the file when OpenCV cannot decode it.
cv::VideoCapture open_video(const std::filesystem::path& file);

/// An MJPG AVI writer (FFmpeg's encoder, OpenCV's built-in one if FFmpeg is missing).
cv::VideoWriter open_mjpeg_writer(const std::filesystem::path& file, double fps, cv::Size size);

/// Builds the colour model from the sample points (their frames are read from the video). Throws
/// VisionError when a sample's frame is past the end or its point outside the image.
ColourModel model_from_video(const std::filesystem::path& video, const std::vector<ColourSample>& samples,
                             const ColourModelOptions& options = {});

/// How a video is tracked offline.
struct OfflineOptions {
  TrackerOptions tracker;
  /// The user's marks on the band (colour_samples.csv): tracking starts at the earliest sampled
  /// frame's points. Empty: near the model's saved region when it has one, else only a band that
  /// nothing else of its colour can be confused with.
  std::vector<ColourSample> samples;
  /// The fusion's wrist estimates (armtrack track --states), in time order on the frames' clock:
  /// reacquisitions take only a candidate inside their gate. Empty: no gate.
  std::vector<WristPrior> priors;
  est::CameraModel camera;  ///< projects the priors (needed when there are priors)
  WristGateOptions gate;
  /// Called with a frame number and a message for the user when what is in view changes (other
  /// objects of the band's colour, a refusal to guess). May be empty.
  std::function<void(int frame, const std::string& message)> say;
};

struct OfflineTrack {
  std::vector<est::PixelDetection> detections;   ///< one per tracked frame, t from frames.csv
  std::vector<BandDetection> frames;             ///< the tracker's answer per frame
  int video_frames = 0;                          ///< frames decoded
  int lookalike_frames = 0;                      ///< frames with another object of the band's colour in view
  std::vector<ColourRegion> largest_lookalikes;  ///< what was in view when the most look-alikes were
  int gated_frames = 0;                          ///< frames that had the fusion's gate
  cv::Rect last_box_px;                          ///< the band's last fix (empty: never found)
  double last_area_px = 0.0;                     ///< its area
};

/// Tracks min(video frames, frames.csv rows) frames; `warning` (optional) says when the counts differ.
/// Throws VisionError when a sample's frame is not among the tracked ones.
OfflineTrack track_video(const std::filesystem::path& video, const std::vector<FrameTime>& times,
                         const ColourModel& model, const OfflineOptions& options = {},
                         std::string* warning = nullptr);

/// The plain-words line of a frame the tracker would not guess on, "" for the others.
std::string refusal_message(const BandDetection& d);

}  // namespace armtrack::vision
