#pragma once
// The scene a webcam sees during a simulated session: the subject's body and arm, a saturated band
// around the wrist rendered as the cylinder it is (so its visible centroid is not exactly the wrist),
// hand and sleeve partly covering it, a cluttered background with an object of similar colour,
// lighting that drifts in brightness and colour temperature, occluders, sensor noise and JPEG
// compression. Used by `armtrack render`, the tests and the vision benchmark.
#include <armtrack/estimator/types.hpp>

#include <opencv2/core.hpp>

#include <climits>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

namespace armtrack::vision {

struct SceneOptions {
  std::uint64_t seed = 1;               ///< clutter layout, noise
  int supersample = 2;                  ///< rendering resolution factor (anti-aliasing)
  cv::Scalar band_bgr{40, 190, 25};     ///< band albedo (saturated green)
  double band_radius_m = 0.027;         ///< band cylinder radius (snug over the wrist)
  double band_width_m = 0.045;          ///< band length along the forearm, centred on the wrist
  double brightness_drift = -1.0 / 3;   ///< overall gain change from start to end of the session
  double warmth_drift = 1.0 / 3;        ///< red gain +x, blue gain -x at the end (colour temperature)
  double noise_sigma = 3.0;             ///< sensor noise, grey levels (1 sigma)
  int jpeg_quality = 0;                 ///< JPEG round trip in render() (0 = none: the writer does it)
  int clutter_objects = 45;             ///< background rectangles and ellipses
  bool distractor = true;               ///< draw an object of similar colour in the background
  double distractor_hue_offset = 15.0;  ///< its hue minus the band's, OpenCV units (2 deg each)
  bool vignetting = true;               ///< darker corners, as real webcams have
};

/// An object of the band's exact colour in view (issue 17): a cushion hanging on the wall behind the
/// patient, or the other hand in a glove of that colour moving across the image in front of them.
/// Drawn with the band's albedo under a brightness-only shading, so its hue is the band's.
struct SceneLookalike {
  enum class Shape { kCushion, kGlove };
  Shape shape = Shape::kCushion;
  cv::Point2d centre_px;                    ///< raw image, at first_frame
  cv::Point2d velocity_px_per_frame{0, 0};  ///< (0, 0) = static
  cv::Size2d size_px{30.0, 26.0};           ///< full width and height, px
  int first_frame = 0;                      ///< in view from this frame ...
  int last_frame = INT_MAX;                 ///< ... to this one, inclusive
  cv::Point2d centre_at(int frame) const {  ///< where it is at `frame`
    return centre_px + velocity_px_per_frame * static_cast<double>(frame - first_frame);
  }
};

/// Joint positions at one frame, world frame, m.
struct ScenePose {
  Eigen::Vector3d p_shoulder_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_elbow_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_wrist_W = Eigen::Vector3d::Zero();
};

struct RenderedFrame {
  cv::Mat bgr;                               ///< the camera image, CV_8UC3
  cv::Point2d wrist_px;                      ///< the projected wrist (raw image), the scoring reference
  cv::Point2d band_centroid_px;              ///< centroid of the band's visible pixels (NaN when none)
  cv::Point2d band_inner_px;                 ///< the band pixel farthest from its edge (a good colour sample)
  double band_pixels = 0.0;                  ///< visible band area, px
  cv::Mat band_mask;                         ///< visible band pixels at image resolution (CV_8U, 0/255)
  bool occluded = false;                     ///< an occluder was drawn over the wrist
  std::vector<cv::Rect> lookalike_boxes_px;  ///< the visible part of each look-alike in view (set_lookalikes)
};

class SceneRenderer {
 public:
  /// Throws VisionError when the camera has no positive image size.
  SceneRenderer(est::CameraModel camera, est::Subject subject, SceneOptions options = {});

  /// Puts the similar-coloured object at this pixel (default: lower left of the image).
  void set_distractor_px(const cv::Point2d& p_px);

  /// The pixels the subject's body and arms cover in any of these poses (CV_8U, 0/255, image
  /// resolution).
  cv::Mat body_mask(const std::vector<ScenePose>& poses) const;

  /// Objects of the band's exact colour to draw (none by default).
  void set_lookalikes(std::vector<SceneLookalike> lookalikes);

  /// Renders one frame. drift in [0, 1] is the lighting drift fraction (0 = start of session);
  /// occluded draws an occluder over the band; frame seeds the noise and the occluder's shape.
  RenderedFrame render(const ScenePose& pose, double drift, bool occluded, int frame) const;

  const est::CameraModel& camera() const { return camera_; }

 private:
  void build_background();
  est::CameraModel camera_;
  est::Subject subject_;
  SceneOptions options_;
  cv::Mat background_;  // supersampled BGR, CV_8UC3, without distractor
  void draw_body(cv::Mat& canvas, cv::Mat& labels, const ScenePose& pose) const;
  void draw_lookalikes(cv::Mat& canvas, cv::Mat& labels, SceneLookalike::Shape shape, int frame) const;
  std::vector<cv::Rect> visible_lookalikes(const cv::Mat& labels, int frame) const;
  cv::Point2d distractor_px_;
  std::vector<SceneLookalike> lookalikes_;
  cv::Mat vignette_;  // CV_32FC3 gains at output resolution
};

/// A place for the distractor: near the image path of the wrist (so the whole-frame search meets
/// it) but at least `clearance_px` from every point of it.
/// `avoid` (optional, CV_8U image-sized): no place where a square of 2 avoid_half_px around it would
/// cover a nonzero pixel (the body, for something on the wall behind it).
cv::Point2d place_distractor(const std::vector<cv::Point2d>& wrist_path_px, cv::Size image,
                             double clearance_px, const cv::Mat& avoid = cv::Mat(), int avoid_half_px = 0);

/// The band's visible area at the start of a motion, px (what "2-4x the band's area" is relative to).
double nominal_band_area_px(const est::CameraModel& camera, const SceneOptions& options,
                            const ScenePose& pose);

/// A static cushion of the band's colour, `area_ratio` times `band_area_px`, placed as
/// place_distractor does (clear of the wrist path by `clearance_px` beyond its own half-size, and in
/// view: off the pixels of `body`, CV_8U, may be empty).
SceneLookalike static_lookalike(const std::vector<cv::Point2d>& wrist_path_px, cv::Size image,
                                double band_area_px, double area_ratio, double clearance_px,
                                const cv::Mat& body = cv::Mat());

/// The other hand in a glove of the band's colour, `area_ratio` times the band's area, crossing the
/// image horizontally at `speed_px_per_frame` (negative: right to left) so that it passes the wrist at
/// `crossing_frame`, never nearer than `clearance_px` (centre to centre) while it is in view. wrist_path_px:
/// one point per frame.
SceneLookalike glove_crossing(const std::vector<cv::Point2d>& wrist_path_px, cv::Size image,
                              double band_area_px, double area_ratio, int crossing_frame,
                              double speed_px_per_frame, double clearance_px);

/// The scenes of `armtrack render --scene` and the vision benchmark (issue 17 adds the look-alikes).
enum class SceneKind {
  kDefault,          ///< the similar-coloured distractor (hue +15) only
  kLookalikeStatic,  ///< a cushion of the band's exact colour, 3x the band's area, near the wrist path
  kLookalikeMoving,  ///< the other hand in a glove of the band's colour, crossing near the band twice
  kLookalikeHidden,  ///< the static cushion, and the band hidden for 1 s in the middle
};
std::optional<SceneKind> parse_scene(std::string_view name);  ///< "default", "lookalike-static", ...
const char* scene_name(SceneKind kind);

/// What a scene adds to a motion: look-alikes, a hidden stretch, whether the distractor is drawn.
struct ScenePlan {
  std::vector<SceneLookalike> lookalikes;
  int hidden_from = -1;  ///< first frame with the band hidden (-1 = none)
  int hidden_to = -1;    ///< one past the last
  bool distractor = true;
  bool hidden(int frame) const { return frame >= hidden_from && frame < hidden_to; }
};

/// The plan of `kind` for a wrist path (one point per frame, raw image) at `fps`; `body` (may be
/// empty): the pixels the subject covers (SceneRenderer::body_mask), where no cushion is hung.
ScenePlan plan_scene(SceneKind kind, const std::vector<cv::Point2d>& wrist_path_px, cv::Size image,
                     double band_area_px, double fps, const cv::Mat& body = cv::Mat());

}  // namespace armtrack::vision
