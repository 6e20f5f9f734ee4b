#pragma once
// Wrist-band tracker (paper section 5.1): back projection of the colour model and cv::CamShift from
// the last window, the band centroid as the spatial mean of the segmented blob. Beyond the paper:
// lost-target logic (weak mass, implausible jump or size -> whole-frame search, and "no detection"
// rather than a wrong one) and robustness to lighting drift (the paper's Fig. 5 problem): each frame
// is first normalised to the channel means of the sampling frames (brightness and colour temperature
// are global gains), and the model adapts slowly on confident frames, anchored to the sampled model
// so it cannot drift away (the failure the paper describes for M_k = a Y_k + (1 - a) M_k-1).
#include <armtrack/vision/band_geometry.hpp>
#include <armtrack/vision/colour_model.hpp>

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>

namespace armtrack::vision {

/// Which point of the segmented blob is reported (band_geometry.hpp).
enum class CentroidMethod {
  kPixelMean,   ///< spatial mean of the blob's pixels, as the paper
  kSilhouette,  ///< centroid of the blob's convex hull
  kBandAxis,    ///< the band's axis centre, the wrist (column fit, least biased)
};

struct TrackerOptions {
  int blob_threshold = 20;                ///< back projection (0..255) above which a pixel is band
  double min_blob_area_px = 12.0;         ///< smaller blobs are noise: no detection
  double max_blob_area_px = 6000.0;       ///< larger blobs are not a wrist band
  double max_area_change = 2.5;           ///< blob area vs the running reference, either way
  double min_mean_backprojection = 70.0;  ///< mean back projection over the blob (low mass -> lost)
  /// A blob found by a whole-frame search must be at least this strong: the band scores about 150,
  /// a similar-coloured object about 70. With the band hidden (the hand over it in a reach towards
  /// the camera), a weak look-alike nearby is "no detection" instead of a lock onto it.
  double min_reacquire_backprojection = 90.0;
  double max_jump_px = 45.0;           ///< centroid step from the prediction while tracking, px
  double search_margin_px = 28.0;      ///< the search region is the last window grown by this, px
  double reacquire_radius_px = 90.0;   ///< whole-frame search: candidates this near the last fix...
  double reacquire_growth_px = 30.0;   ///< ... plus this per frame lost (0 radius = anywhere)
  int search_downsample = 2;           ///< the whole-frame search runs at 1/this resolution
  bool normalise_lighting = true;      ///< gain each channel to the sampling frames' means
  double model_update_rate = 0.05;     ///< adaptive model (0 = fixed model, the plain paper)
  double min_update_confidence = 0.4;  ///< only frames at least this confident update the model
  double anchor_weight = 0.5;          ///< share of the sampled model in the model used
  int update_every = 4;                ///< update the model every this many confident frames
  int camshift_iterations = 10;        ///< CamShift termination (with 0.5 px)
  CentroidMethod centroid = CentroidMethod::kBandAxis;  ///< see band_geometry.hpp
};

/// One frame's answer.
struct BandDetection {
  bool found = false;       ///< false: no detection (lost, occluded)
  cv::Point2d centroid_px;  ///< the band centre (options.centroid), raw image, x right, y down
  cv::RotatedRect ellipse;  ///< CamShift's ellipse (full axis lengths)
  double area_px = 0.0;     ///< blob pixels
  double confidence = 0.0;  ///< 0..1: mean back projection x area consistency
  bool reacquired = false;  ///< found by a whole-frame search this frame
};

class Tracker {
 public:
  explicit Tracker(ColourModel model, TrackerOptions options = {});

  /// Tracks one 8-bit BGR frame (any size, but the same every call).
  BandDetection track(const cv::Mat& bgr);
  /// Forgets the window (next frame searches the whole image); keeps the model.
  void reset();

  const ColourModel& model() const { return model_; }  ///< the model in use (adapted)
  const TrackerOptions& options() const { return options_; }
  std::uint64_t frames() const { return frames_; }
  std::uint64_t lost_frames() const { return lost_frames_; }  ///< frames without detection
  bool tracking() const { return tracking_; }

  /// A candidate blob; public for the tests and the benchmark's diagnostics.
  struct Blob {
    bool valid = false;
    cv::Point2d centroid_px;
    cv::RotatedRect ellipse;
    cv::Rect bbox;  ///< image coordinates
    double area_px = 0.0;
    double mean_bp = 0.0;
  };

 private:
  void update_lighting(const cv::Mat& bgr);
  void back_project(const cv::Mat& bgr_roi, cv::Mat& hsv, cv::Mat& bp) const;
  Blob segment(const cv::Mat& bgr, const cv::Rect& roi, const cv::Rect& window, cv::Mat* hsv_out,
               cv::Mat* mask_out) const;
  Blob search_whole_frame(const cv::Mat& bgr) const;
  bool plausible(const Blob& b, bool check_jump) const;
  void accept(const Blob& b, const cv::Mat& hsv_roi, const cv::Mat& mask_roi, bool reacquired,
              BandDetection& out);
  void adapt_model(const cv::Mat& hsv, const cv::Mat& mask);

  ColourModel model_;
  cv::Mat sampled_hist_;  // the model as sampled, the anchor
  cv::Mat adapted_hist_;  // running average of confident frames' blobs
  TrackerOptions options_;
  cv::Mat lut_;  // CV_8UC3 per-channel lighting gains
  bool tracking_ = false;
  cv::Rect window_;
  cv::Point2d last_centroid_px_;
  cv::Point2d velocity_px_;  // per frame
  bool have_last_ = false;
  double ref_area_px_ = 0.0;
  int lost_streak_ = 0;
  int confident_frames_ = 0;
  std::uint64_t frames_ = 0;
  std::uint64_t lost_frames_ = 0;
};

}  // namespace armtrack::vision
