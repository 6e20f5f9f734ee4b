#pragma once
// Wrist-band tracker (paper section 5.1): back projection of the colour model and cv::CamShift from
// the last window, the band centroid as the spatial mean of the segmented blob. Beyond the paper:
// lost-target logic (weak mass, implausible jump or size -> whole-frame search, and "no detection"
// rather than a wrong one) and robustness to lighting drift (the paper's Fig. 5 problem): each frame
// is first normalised to the channel means of the sampling frames (brightness and colour temperature
// are global gains), and the model adapts slowly on confident frames, anchored to the sampled model
// so it cannot drift away (the failure the paper describes for M_k = a Y_k + (1 - a) M_k-1).
//
// Which blob is the band (issue 17). CAMSHIFT, as the paper uses it, is a local tracker: it starts
// from a window on the target and follows it. So the tracker starts where the user marked the band
// (start_at: the colour samples), or near the band's last-known region (start_near: a saved model),
// or on the single candidate inside the fusion's gate; with none of these and several regions of the
// band's colour in view it refuses to guess. A candidate farther from the last fix than a wrist can
// move in the time since is not the band; a whole-frame reacquisition takes only a candidate inside
// the fusion's gate when there is one (wrist_gate.hpp). Every other region of the band's colour is a
// look-alike (lookalikes.hpp): followed from search to search, never taken for the band, and named
// to the user.
#include <armtrack/vision/band_geometry.hpp>
#include <armtrack/vision/colour_model.hpp>
#include <armtrack/vision/lookalikes.hpp>
#include <armtrack/vision/wrist_gate.hpp>

#include <opencv2/core.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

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
  double max_jump_px = 45.0;       ///< centroid step from the prediction while tracking, px
  double search_margin_px = 28.0;  ///< the search region is the last window grown by this, px
  /// How fast the band can move in the image: 3 m/s at the nearest the wrist comes to the camera
  /// (max_wrist_speed_px_s(camera, subject); this default is the reference webcam's 1.44 m). A
  /// candidate farther from the last fix than this times the time since, plus reach_margin_px, is not
  /// the band.
  double max_speed_px_s = 1250.0;
  double reach_margin_px = 20.0;  ///< see max_speed_px_s (the band's own size and jitter), px
  double start_radius_px = 80.0;  ///< start_near: the band is taken within this of its region, px
  double frame_period_s = 0.04;   ///< track(bgr) without a time: frames this far apart, s
  /// While tracking, the whole frame is searched for look-alikes every this many frames when some are
  /// in view (to follow them), and every lookalike_scan_idle frames when none is (to see one come);
  /// 0 = never (only the searches after a loss).
  int lookalike_scan_every = 5;
  int lookalike_scan_idle = 25;
  LookalikeOptions lookalikes;         ///< how look-alikes are followed (max_speed_px_s is set from above)
  int search_downsample = 2;           ///< the whole-frame search runs at 1/this resolution
  bool normalise_lighting = true;      ///< gain each channel to the sampling frames' means
  double model_update_rate = 0.05;     ///< adaptive model (0 = fixed model, the plain paper)
  double min_update_confidence = 0.4;  ///< only frames at least this confident update the model
  double anchor_weight = 0.5;          ///< share of the sampled model in the model used
  int update_every = 4;                ///< update the model every this many confident frames
  int camshift_iterations = 10;        ///< CamShift termination (with 0.5 px)
  CentroidMethod centroid = CentroidMethod::kBandAxis;  ///< see band_geometry.hpp
};

/// Why a frame has no detection.
enum class Miss {
  kNone,            ///< the band was found
  kNotInView,       ///< nothing of the band's colour where the band can be
  kOnlyLookalikes,  ///< only look-alikes (or regions out of the band's reach) in view
  kOutsideGate,     ///< a candidate, but outside the fusion's gate
  kAmbiguous,       ///< several candidates (now or since the start) and nothing says which is the
                    ///< band: not guessing
};

/// One frame's answer.
struct BandDetection {
  bool found = false;                    ///< false: no detection (lost, occluded)
  cv::Point2d centroid_px;               ///< the band centre (options.centroid), raw image, x right, y down
  cv::RotatedRect ellipse;               ///< CamShift's ellipse (full axis lengths)
  double area_px = 0.0;                  ///< blob pixels
  double confidence = 0.0;               ///< 0..1: mean back projection x area consistency
  bool reacquired = false;               ///< found by a whole-frame search this frame
  Miss miss = Miss::kNone;               ///< why not found
  bool searched = false;                 ///< a whole-frame search ran this frame (the look-alikes are fresh)
  std::vector<ColourRegion> candidates;  ///< kAmbiguous: the regions it would not choose between
};

/// What the tracker knows of one frame besides its pixels.
struct FrameInput {
  double t_s = std::numeric_limits<double>::quiet_NaN();  ///< exposure time, s (NaN: frame_period_s on)
  const ImageGate* gate = nullptr;                        ///< the fusion's gate, if there is one
};

class Tracker {
 public:
  explicit Tracker(ColourModel model, TrackerOptions options = {});

  /// Tracks one 8-bit BGR frame (any size, but the same every call).
  BandDetection track(const cv::Mat& bgr, const FrameInput& input = {});
  /// Forgets the window, the last fix and any regions it refused to choose between (next frame
  /// searches the whole image); keeps the model.
  void reset();
  /// The band is under these points (the user's colour samples) at t_s: the first search window.
  void start_at(const std::vector<cv::Point2d>& points_px, double t_s);
  /// The band was last seen in `box_px` (a saved model's region), at an unknown time: it is taken
  /// within start_radius_px of it; elsewhere only when nothing else of its colour is in view.
  /// `area_px` > 0: its area then (the reference for the size checks).
  void start_near(const cv::Rect& box_px, double area_px);
  /// Sets TrackerOptions::max_speed_px_s (the camera and the arm became known).
  void set_max_speed_px_s(double px_s);
  /// The look-alikes the last whole-frame search saw, largest first.
  std::vector<ColourRegion> lookalikes() const { return lookalikes_.in_view(); }
  /// The last fix's box (empty before the first).
  const cv::Rect& last_box() const { return window_; }
  double reference_area_px() const { return ref_area_px_; }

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
  /// The regions of the band's colour at 1/factor resolution of at least min_area_px.
  std::vector<ColourRegion> search_whole_frame(const cv::Mat& bgr, int factor, double min_area_px) const;
  void scan_lookalikes(const cv::Mat& bgr, double t_s);
  int choose(const std::vector<ColourRegion>& regions, double t_s, const ImageGate* gate, BandDetection& out);
  bool within_reach(const ColourRegion& r, double t_s) const;
  double area_limit() const;
  bool area_fits(double area_px) const;
  /// A known look-alike, or a region that cannot be the band (too big for a band, out of its reach
  /// since the last fix, or far bigger than it was): a look-alike even while the band is lost.
  bool certainly_not_band(const ColourRegion& r, double t_s) const;
  bool plausible(const Blob& b, bool check_jump) const;
  BandDetection reacquire(const cv::Mat& bgr, double t_s, const ImageGate* gate);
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
  // Where the band was last known to be: the last fix, the colour samples or a saved region.
  enum class Anchor { kNone, kFix, kSamples, kRegion };
  Anchor anchor_ = Anchor::kNone;
  cv::Point2d anchor_px_;
  cv::Rect anchor_box_px_;
  double anchor_t_s_ = 0.0;
  double last_t_s_ = 0.0;
  LookalikeTracks lookalikes_;
  // Several regions of the band's colour were in view with no band history to choose by: a region
  // alone in view later may be the look-alike (the band hidden), so only a gate or a fix decides.
  bool undecided_ = false;
  std::uint64_t last_scan_frame_ = 0;  // frames_ at the last whole-frame search
  double ref_area_px_ = 0.0;
  int lost_streak_ = 0;
  int confident_frames_ = 0;
  std::uint64_t frames_ = 0;
  std::uint64_t lost_frames_ = 0;
};

}  // namespace armtrack::vision
